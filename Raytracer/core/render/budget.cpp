#include "render/budget.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "base/check.h"
#include "base/error.h"
#include "render/progressive.h"
#include "render/render.h"
#include "sampling/sampler.h"

namespace rt {

namespace {

// The most samples per pixel a budget may choose (the --spp row's maximum).
constexpr int max_budget_spp = 65536;

// Sobol's convergence by integrator: the variance of a pixel's mean falls
// about as samples^-a. Whitted's fell 2.8 times a doubling (a = 1.5; the
// median over the accuracy sweep's scenes from 2 to 256 spp; its integrand
// has the pixel's and a light sample's dimensions alone), a path tracer's
// about 2.2 (materials' 1.4 to 1.9): a = 1, as independent samples'.
constexpr double variance_rate(IntegratorKind kind) { return kind == IntegratorKind::Whitted ? 1.5 : 1.0; }

// A pilot: the mean and the variance of the mean (per channel) of the
// pixels of its patches, at the image's own resolution.
struct Pilot {
    std::vector<glm::vec3> mean, variance;  // per pilot pixel, patch by patch (pilot_patch^2 pixels each)
    double work = 0.0, seconds = 0.0;
    double timed = 0.0;  // twice its faster stream's seconds: its cost, less a burst of load on one stream
};

constexpr int pilot_patch = 4;  // patches of 4 x 4 pixels: their means estimate a smooth bias with less noise

// The pilot pixels: patches of size x size pixels on a grid over the image,
// each jittered in its cell by the seed, as (x, y) of each patch's top-left
// pixel.
std::vector<glm::ivec2> pilot_patches(int width, int height, int pixels, std::uint64_t seed, int size = pilot_patch) {
    const int wanted = std::max(1, pixels / (size * size));
    int gx = std::max(1, int(std::lround(std::sqrt(double(wanted) * width / height))));
    gx = std::clamp(gx, 1, std::max(1, width / size));
    const int gy = std::clamp(wanted / gx, 1, std::max(1, height / size));
    std::vector<glm::ivec2> out;
    for (int j = 0; j < gy; ++j)
        for (int i = 0; i < gx; ++i) {
            const int x0 = i * width / gx, x1 = (i + 1) * width / gx, y0 = j * height / gy, y1 = (j + 1) * height / gy;
            const std::uint64_t h = hash(seed, std::uint64_t(j) * 65536u + std::uint64_t(i));
            const int rx = std::max(1, x1 - x0 - size + 1), ry = std::max(1, y1 - y0 - size + 1);
            out.push_back({x0 + int(h % std::uint64_t(rx)), y0 + int((h >> 32) % std::uint64_t(ry))});
        }
    // A seeded shuffle (Fisher-Yates): any prefix is a random subset of the
    // cells, so the first round sees the whole image.
    for (std::size_t i = out.size(); i > 1; --i) std::swap(out[i - 1], out[hash(seed, 0x5bu + i) % i]);
    return out;
}

// Two independent streams of one method's samples (the seed's scramble and
// another's, hash(seed, salt)), each summed over its samples so far at the
// pixels its pass marks active (every pixel without a mask).
struct Streams {
    std::array<RenderSettings, 2> p;
    std::array<Image, 2> sums;
    std::array<int, 2> done{0, 0};
    std::array<PassState, 2> pass;

    Streams(const RenderSettings& s, std::uint64_t salt, const PassState& first, const PassState& second)
        : p{s, s}, sums{Image(s.width, s.height), Image(s.width, s.height)}, pass{first, second} {
        p[1].seed = hash(s.seed, salt);
    }
    // Samples [done, last) of stream k; false where cancelled.
    bool add(int k, int last, const Scene& scene, RayStats& stats, const TileCallback& on_tile,
             const std::atomic<bool>* cancel) {
        const RenderResult r =
            render_samples(scene, p[k], done[k], last, sums[k], nullptr, on_tile, cancel, {}, pass[k]);
        stats += r.stats;
        if (r.cancelled) return false;
        done[k] = last;
        return true;
    }
    // Pixel i's stream k mean in channel ch.
    double pixel(int k, std::size_t i, int ch) const { return double(sums[k].pixels[i][ch]) / double(done[k]); }
    // Pixel i's difference of the two means in channel ch (both streams at
    // i, at the same count): E[(A - B)^2] = 2 var(A).
    double diff(std::size_t i, int ch) const { return pixel(0, i, ch) - pixel(1, i, ch); }
};

// A budget's render of one method: stream 0 is the image, at every pixel;
// stream 1, the witness, runs the same samples of an independent scramble
// at the witness pixels alone (a share of the image on a jittered grid).
// There the two streams' difference estimates the variance of one stream's
// pixel mean, (A - B)^2 / 2: independent replicates of a randomized
// quasi-Monte Carlo estimate (Owen 1997; L'Ecuyer and Lemieux 2002). So
// the image is one Sobol' stream, which converges faster than the mean of
// two streams of half its samples (original-next's Whitted at 16 spp:
// 0.40 against 0.59), and its error is measured without the overstatement
// of one stream's halves (its even and odd samples fall in different
// strata).
struct Witnessed {
    Streams s;

    Image odd;                           // the image stream's odd samples' sums (add_image), for its halves
    bool halves = true;                  // odd holds every odd sample so far (not after a trial's samples taken over)
    const std::vector<std::size_t>* at;  // the witness pixels (y * width + x)

    Witnessed(const RenderSettings& settings, const PassState& witness, const std::vector<std::size_t>& pixels)
        : s(settings, 0xe770ull, PassState{}, witness), odd(settings.width, settings.height), at(&pixels) {}
    int samples() const { return s.done[0]; }
    // The image stream's samples to last, its odd ones kept apart too.
    bool add_image(int last, const Scene& scene, RayStats& stats, const TileCallback& on_tile,
                   const std::atomic<bool>* cancel) {
        s.pass[0].odd = &odd;
        const bool ok = s.add(0, last, scene, stats, on_tile, cancel);
        s.pass[0].odd = nullptr;
        return ok;
    }
    // The image's heaviest pixels by its stream's halves (the means of its
    // even and odd samples): the k of the most variance by that figure,
    // which overstates Sobol's (it only ranks them here). None where the
    // halves are not kept.
    std::vector<std::size_t> heaviest(std::size_t k) const {
        const std::size_t n = s.sums[0].pixels.size();
        const int done = s.done[0], n_odd = done / 2, n_even = done - n_odd;
        if (!halves || n_odd == 0 || k == 0 || k >= n) return {};
        std::vector<double> h(n);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 o = glm::dvec3(odd.pixels[i]), e = glm::dvec3(s.sums[0].pixels[i]) - o;
            const glm::dvec3 d = e / double(n_even) - o / double(n_odd);
            const double x = glm::dot(d, d);
            h[i] = std::isfinite(x) ? x : 0.0;  // a strict order for nth_element
        }
        std::vector<std::size_t> order(n);
        std::iota(order.begin(), order.end(), std::size_t(0));
        std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(k), order.end(),
                         [&](std::size_t a, std::size_t b) { return h[a] > h[b]; });
        order.resize(k);
        return order;
    }
    // variance(), with the heavy pixels (where the witness stream runs too,
    // out of the witness's grid) counted each, the rest as the witness
    // pixels' mean among them.
    double variance_heavy(const std::vector<std::size_t>& heavy, const std::vector<std::uint8_t>& is_heavy) const {
        auto w = [&](std::size_t i) {
            const glm::dvec3 v = pixel_variance(i);
            return (v.x + v.y + v.z) / 3.0;
        };
        const std::size_t n = s.sums[0].pixels.size();
        double heavy_sum = 0.0, rest = 0.0;
        std::size_t rest_count = 0;
        for (const std::size_t i : heavy) heavy_sum += w(i);
        for (const std::size_t i : *at)
            if (!is_heavy[i]) {
                rest += w(i);
                ++rest_count;
            }
        if (rest_count == 0 || heavy.empty()) return variance();
        return (heavy_sum + double(n - heavy.size()) * rest / double(rest_count)) / double(n);
    }
    // The image's variance per pixel in each channel: the witness pixels'
    // mean of (A - B)^2 / 2.
    glm::dvec3 channel_variance() const {
        return variance_over(at->size(), [&](std::size_t j) { return (*at)[j]; });
    }
    // That variance per pixel and channel.
    double variance() const {
        const glm::dvec3 v = channel_variance();
        return (v.x + v.y + v.z) / 3.0;
    }
    // The same over every pixel, where both streams cover the image (a
    // path tracer's trial).
    double whole_variance() const {
        const glm::dvec3 v = variance_over(s.sums[0].pixels.size(), [](std::size_t i) { return i; });
        return (v.x + v.y + v.z) / 3.0;
    }
    // The mean of (A - B)^2 / 2 per channel over n pixels, pixel(j) the
    // j-th's index.
    template <class F>
    glm::dvec3 variance_over(std::size_t n, F pixel) const {
        glm::dvec3 v(0.0);
        for (std::size_t j = 0; j < n; ++j) v += pixel_variance(pixel(j));
        return n == 0 ? v : v / double(n);
    }
    // Pixel i's (A - B)^2 / 2 per channel (both streams there).
    glm::dvec3 pixel_variance(std::size_t i) const {
        glm::dvec3 v(0.0);
        for (int ch = 0; ch < 3; ++ch) v[ch] = s.diff(i, ch) * s.diff(i, ch) / 2.0;
        return v;
    }
    // The image's mean radiance.
    double mean() const {
        double sum = 0.0;
        for (const glm::vec3& c : s.sums[0].pixels) sum += double(c.x) + double(c.y) + double(c.z);
        return sum / (3.0 * double(s.done[0]) * double(s.sums[0].pixels.size()));
    }
    double pixel_mean(std::size_t i, int ch) const { return s.pixel(0, i, ch); }
    // A time budget's last pass at a share of the pixels (last_pass):
    // those pixels take samples() more, to twice samples(), the image's
    // stream alone. The streams' figures above stand for samples(). False
    // where cancelled, as add's.
    bool add_at_share(const std::vector<std::uint8_t>& pixels, const Scene& scene, RayStats& stats,
                      const TileCallback& on_tile, const std::atomic<bool>* cancel) {
        PassState pass;
        pass.active = &pixels;
        const RenderResult r =
            render_samples(scene, s.p[0], s.done[0], 2 * s.done[0], s.sums[0], nullptr, on_tile, cancel, {}, pass);
        stats += r.stats;
        doubled = &pixels;
        return !r.cancelled;
    }
    // Pixel i's samples in the image.
    int samples_at(std::size_t i) const { return doubled != nullptr && (*doubled)[i] ? 2 * s.done[0] : s.done[0]; }
    Image image() const {
        Image out(s.p[0].width, s.p[0].height);
        for (std::size_t i = 0; i < out.pixels.size(); ++i)
            out.pixels[i] = s.sums[0].pixels[i] / float(std::max(1, samples_at(i)));
        return out;
    }
    const std::vector<std::uint8_t>* doubled = nullptr;  // the pixels the last pass doubled (add_at_share)
};

// Calls f with the index (y * width + x) of each pixel of the patches, patch
// by patch: the order of a pilot's pixels.
template <class F>
void each_pixel(const std::vector<glm::ivec2>& patches, int width, int height, F&& f) {
    for (const glm::ivec2& c : patches)
        for (int y = c.y; y < std::min(height, c.y + pilot_patch); ++y)
            for (int x = c.x; x < std::min(width, c.x + pilot_patch); ++x) f(std::size_t(y) * width + x);
}

// A pilot: two independent streams of p.spp / 2 samples each at the
// patches' pixels (p.seed's and another's scramble of p.sampler), whose
// difference estimates the variance of the pixel's mean at p.spp samples.
Pilot run_pilot(const Scene& scene, const RenderSettings& p, const std::vector<glm::ivec2>& patches,
                const std::atomic<bool>* cancel) {
    std::vector<std::uint8_t> active(std::size_t(p.width) * std::size_t(p.height), 0);
    auto each = [&](auto&& f) { each_pixel(patches, p.width, p.height, f); };
    each([&](std::size_t i) { active[i] = 1; });
    PassState pass;
    pass.active = &active;
    RenderSettings q = p;
    q.spp = p.spp / 2;  // spp is even
    Streams st(q, 0x5eedull, pass, pass);
    RayStats stats;
    Pilot out;
    std::array<double, 2> took{};
    for (int k = 0; k < 2; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        if (!st.add(k, q.spp, scene, stats, {}, cancel)) throw Cancelled();
        took[std::size_t(k)] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    out.seconds = took[0] + took[1];
    out.timed = 2.0 * std::min(took[0], took[1]);
    out.work = double(stats.box_tests + stats.object_tests + stats.rays());
    if (!(out.work > 0.0)) out.work = out.seconds;  // a build without counters (RT_STATS=0): time is the work
    // Per channel: the mean of both streams, and its variance ((A - B) / 2)^2.
    auto mean = [&](std::size_t i, int ch) { return float((st.pixel(0, i, ch) + st.pixel(1, i, ch)) / 2.0); };
    auto variance = [&](std::size_t i, int ch) { return float(st.diff(i, ch) * st.diff(i, ch) / 4.0); };
    each([&](std::size_t i) {
        out.mean.emplace_back(mean(i, 0), mean(i, 1), mean(i, 2));
        out.variance.emplace_back(variance(i, 0), variance(i, 1), variance(i, 2));
    });
    return out;
}

void append(Pilot& a, const Pilot& b) {
    a.mean.insert(a.mean.end(), b.mean.begin(), b.mean.end());
    a.variance.insert(a.variance.end(), b.variance.begin(), b.variance.end());
    a.work += b.work;
    a.seconds += b.seconds;
    a.timed += b.timed;
}

double mean_of(const std::vector<glm::vec3>& v) {
    double s = 0.0;
    for (const glm::vec3& p : v) s += double(p.x) + double(p.y) + double(p.z);
    return s / (3.0 * double(v.size()));
}

std::string percent(double x) {
    char b[32];
    std::snprintf(b, sizeof b, x >= 0.1 ? "%.1f %%" : "%.2f %%", 100.0 * x);
    return b;
}

std::string seconds_text(double s) {
    char b[32];
    std::snprintf(b, sizeof b, s >= 10.0 ? "%.0f s" : s >= 1.0 ? "%.1f s" : "%.2f s", s);
    return b;
}

// Whitted's squared bias from patches of pixels where both Whitted's and
// path tracing's images are known with their variances. Per patch and
// channel, x = (w - t)^2 - var(w) - var(t) of the patch means: unbiased for
// the squared bias of the patch's mean (a smooth bias is the pixels'), with
// q times less noise than per pixel.
struct PatchBias {
    double sum = 0.0, sum2 = 0.0, dsum = 0.0, dsum2 = 0.0;
    std::size_t count = 0;
    // One patch's channel: the sums over its q pixels of Whitted's and the
    // truth's means and of their variances.
    void add(double w, double t, double vw, double vt, double q) {
        const double d = (w - t) / q;
        add_x(d * d - (vw + vt) / (q * q), d);
    }
    // The same from two independent images of the truth, ta and tb: the
    // product of the two differences is unbiased for the squared bias
    // with no estimate of the truth's variance to subtract, which a
    // witness of a few hundred pixels misjudges where rare bright paths
    // make most of it.
    void add_pair(double w, double ta, double tb, double vw, double q) {
        const double da = (w - ta) / q, db = (w - tb) / q;
        add_x(da * db - vw / (q * q), (da + db) / 2.0);
    }
    void add_x(double x, double d) {
        sum += x;
        sum2 += x * x;
        dsum += d;
        dsum2 += d * d;
        ++count;
    }
    double cn() const { return double(std::max<std::size_t>(count, 1)); }
    double dof() const { return std::max(1.0, cn() - 1.0); }
    double mean() const { return sum / cn(); }
    double se() const { return std::sqrt(std::max(0.0, sum2 / cn() - mean() * mean()) / dof()); }
    // Counted: the estimate where it stands a standard error above 0, at
    // least what the mean difference is sure of, 2 standard errors below
    // it (its square is a lower bound of the squared bias, by Jensen, with
    // far less noise, where Whitted misses light everywhere). Counting only
    // an estimate 2 standard errors above 0 chose Whitted on cornell at 1 s
    // from 850 pilot pixels (error 0.39 where path tracing's was 0.23): a
    // bias wrongly left out never averages away. Counting every estimate
    // above 0 counted noise where Whitted is exact.
    double counted() const {
        const double dmean = dsum / cn(), dse = std::sqrt(std::max(0.0, dsum2 / cn() - dmean * dmean) / dof());
        const double sure_mean = std::max(0.0, std::fabs(dmean) - 2.0 * dse);
        return std::max(mean() > se() ? mean() : 0.0, sure_mean * sure_mean);
    }
    // An upper figure: the estimate 2 standard errors up, for a switch to
    // Whitted on trial, which a bias counted low would make for good (on
    // cornell at 16 x 16 the count was 19 % where the bias is 32 %).
    double upper() const { return std::max(counted(), mean() + 2.0 * se()); }
};

// The room an error target leaves candidate c's noise: the target squared
// less its bias two standard errors up, so a target is met with that
// confidence (default's 28 % against a target of 30 % left a room of
// noise, Whitted was chosen in one run of three, and its render went to 8
// times its plan). <= 0: the bias alone may exceed the target.
double target_room(const BudgetCandidate& c, double target) { return target * target - c.bias2 - 2.0 * c.bias2_se; }

// Estimates every candidate's variance, bias and cost from the pilots so
// far and chooses (into out: its candidates, chosen and settings, which
// hold the scene's settings on entry). norm: 1 / the image's mean radiance
// squared; fixed_scale: seconds per work, 0 for measured.
void choose(BudgetChoice& out, const std::vector<Pilot>& pilots, const BudgetSettings& budget, double norm,
            double fixed_scale) {
    out.pilot_pixels = int(pilots[0].mean.size());
    const SceneSettings& base = out.settings;
    double total_work = 0.0, total_seconds = 0.0, total_timed = 0.0;
    for (std::size_t k = 0; k < out.candidates.size(); ++k) {
        BudgetCandidate& c = out.candidates[k];
        const Pilot& pl = pilots[k];
        c.pilot_seconds = pl.seconds;
        c.work_per_spp = pl.work / budget.pilot_spp * double(base.width) * double(base.height) / double(pl.mean.size());
        total_work += pl.work;
        total_seconds += pl.seconds;
        total_timed += pl.timed;
    }
    out.seconds_per_work = fixed_scale > 0.0 ? fixed_scale : total_seconds / total_work;
    // Measured costs: each candidate's work weighted by its pilot's seconds
    // per work against all pilots' (within 0.7 to 1.4 of it). The counts
    // leave out the light sampling's arithmetic: per unit of work, cornell's
    // path tracer by solid angle took 12.9 ns, by area 10.6 ns, and area's
    // 64 spp came in 0.53 s where solid angle's took 0.74 s at the same
    // error. A pilot's seconds here are twice its faster stream's: on
    // default at its own 0.13 s (pilots of 1 to 3 ms), path tracing with 4
    // light samples by area came out 0.56 to 0.97 times the mean over four
    // runs timed whole, 0.76 to 0.83 so.
    if (fixed_scale <= 0.0 && total_timed > 0.0)
        for (std::size_t k = 0; k < out.candidates.size(); ++k)
            if (pilots[k].work > 0.0 && pilots[k].timed > 0.0)
                out.candidates[k].work_per_spp *=
                    std::clamp(pilots[k].timed / pilots[k].work / (total_timed / total_work), 0.7, 1.4);

    // Each integrator's pilots pooled: the mean of its candidates' pilot
    // images, and that mean's per-pixel variance. Its light samples and
    // strategy change the noise, not the expectation, so Whitted's bias is
    // one figure, measured against path tracing's pooled image, the truth.
    const std::size_t n = pilots[0].mean.size();
    auto pooled = [&](IntegratorKind kind, std::vector<glm::vec3>& mean, std::vector<glm::vec3>& var) {
        mean.assign(n, glm::vec3(0.0f));
        var.assign(n, glm::vec3(0.0f));
        const float count = float(std::count_if(out.candidates.begin(), out.candidates.end(),
                                                [&](const BudgetCandidate& c) { return c.integrator == kind; }));
        for (std::size_t k = 0; k < out.candidates.size(); ++k) {
            if (out.candidates[k].integrator != kind) continue;
            for (std::size_t i = 0; i < n; ++i) {
                mean[i] += pilots[k].mean[i] / count;
                var[i] += pilots[k].variance[i] / (count * count);
            }
        }
    };
    std::vector<glm::vec3> truth, truth_var, whitted, whitted_var;
    pooled(IntegratorKind::Path, truth, truth_var);
    pooled(IntegratorKind::Whitted, whitted, whitted_var);
    // Whitted's bias over the pilots' patches (pilot_patch^2 pixels each).
    const std::size_t per_patch = std::size_t(pilot_patch) * std::size_t(pilot_patch);
    PatchBias bias;
    for (std::size_t b = 0; b + per_patch <= n; b += per_patch)
        for (int ch = 0; ch < 3; ++ch) {
            double w = 0.0, t = 0.0, vw = 0.0, vt = 0.0;
            for (std::size_t i = b; i < b + per_patch; ++i) {
                w += double(whitted[i][ch]);
                t += double(truth[i][ch]);
                vw += double(whitted_var[i][ch]);
                vt += double(truth_var[i][ch]);
            }
            bias.add(w, t, vw, vt, double(per_patch));
        }
    const double counted = bias.counted() * norm;

    // Each candidate's variance: the mean of its pilot pixels', in two
    // parts. Its tail, the n / 64 pixels of the most variance, is its
    // integrator's candidates' mean tail: rare bright paths (caustics,
    // light seen through glass) make most of the variance, the same for
    // every candidate of one integrator, and the pilot that missed them
    // showed the least figure and was chosen (cornell at 0.31 s: path
    // tracing's 0.06 where its render's was about 4). The rest is its own.
    const std::size_t top = std::max<std::size_t>(1, n / 64);
    std::vector<double> body(out.candidates.size());
    std::array<double, 2> tail_sum{0.0, 0.0}, tail_count{0.0, 0.0};  // by integrator: path, Whitted
    auto kind_of = [&](std::size_t k) { return out.candidates[k].integrator == IntegratorKind::Whitted ? 1 : 0; };
    for (std::size_t k = 0; k < out.candidates.size(); ++k) {
        std::vector<double> d;
        d.reserve(n);
        for (const glm::vec3& v : pilots[k].variance) d.push_back(double(v.x) + double(v.y) + double(v.z));
        const auto cut = d.end() - std::ptrdiff_t(std::min(top, d.size()));
        std::nth_element(d.begin(), cut, d.end());
        for (auto it = d.begin(); it != d.end(); ++it) (it < cut ? body[k] : tail_sum[kind_of(k)]) += *it;
        tail_count[kind_of(k)] += 1.0;
    }
    for (std::size_t k = 0; k < out.candidates.size(); ++k) {
        BudgetCandidate& c = out.candidates[k];
        const double var = body[k] + tail_sum[kind_of(k)] / tail_count[kind_of(k)];
        c.variance = var / (3.0 * double(n)) * budget.pilot_spp * norm;
        if (c.integrator != IntegratorKind::Whitted) continue;
        c.bias2_measured = bias.mean() * norm;
        c.bias2_se = bias.se() * norm;
        c.bias2 = counted;
    }

    // The choice.
    const double left = budget.time > 0.0f ? double(budget.time) - out.pilot_seconds : 0.0;
    std::size_t best = 0;
    for (std::size_t k = 0; k < out.candidates.size(); ++k) {
        BudgetCandidate& c = out.candidates[k];
        const double per_spp = c.work_per_spp * out.seconds_per_work;
        if (budget.time > 0.0f) {
            c.spp = int(std::clamp(std::floor(left / per_spp), 1.0, double(max_budget_spp)));
        } else {
            const double room = target_room(c, double(budget.error));
            const bool out_of_it = out.whitted_out && c.integrator == IntegratorKind::Whitted;
            c.meets = !out_of_it && room > 0.0 && c.variance / room <= double(max_budget_spp);
            c.spp =
                c.meets ? int(std::clamp(std::ceil(c.variance / room), 1.0, double(max_budget_spp))) : max_budget_spp;
        }
        c.predicted_error = std::sqrt(c.bias2 + c.variance / c.spp);
        c.predicted_seconds = per_spp * c.spp;
        const BudgetCandidate& b = out.candidates[best];
        const bool better = budget.time > 0.0f   ? c.predicted_error < b.predicted_error
                            : c.meets != b.meets ? c.meets
                            : c.meets            ? c.predicted_seconds < b.predicted_seconds
                                                 : c.predicted_error < b.predicted_error;
        if (k > 0 && better) best = k;
    }
    out.chosen = best;
    const BudgetCandidate& c = out.candidates[best];
    out.too_small = budget.time > 0.0f && left < c.work_per_spp * out.seconds_per_work;
    out.unmet = budget.error > 0.0f && !c.meets;
    out.settings.integrator = c.integrator;
    out.settings.light_samples = c.light_samples;
    out.settings.light_strategy = c.light_strategy;
    out.settings.sampler = SamplerKind::Sobol;
    out.settings.noise = 0.0f;
    out.settings.spp = c.spp;
}

// The render time an error target's first round of pilots plans, which the
// second round takes pilot_share of: the chosen one's cost per sample
// times the most samples any candidate of its integrator needs to meet the
// target (the chosen one's plan where none meets it), its variance falling
// as Sobol's does (variance_rate) from the pilots' samples.
double planned_seconds(const BudgetChoice& ch, double target, int pilot_spp) {
    const BudgetCandidate& c = ch.candidates[ch.chosen];
    double most = -1.0;
    for (const BudgetCandidate& o : ch.candidates) {
        const double room = target_room(o, target);
        if (!o.meets || o.integrator != c.integrator || !(room > 0.0)) continue;
        const double p = double(pilot_spp);
        most = std::max(most, p * std::pow(o.variance / (p * room), 1.0 / variance_rate(o.integrator)));
    }
    const double spp = most >= 0.0 ? std::min(most, double(max_budget_spp)) : double(c.spp);
    return spp * c.work_per_spp * ch.seconds_per_work;
}

// Whether Whitted's bias (as counted) is near an error target, half to 1.5
// times it, where the choice turns on it: 256 pixels put default's at 21 %
// for a target of 30 %, Whitted was chosen, and 33 % came out (its error
// is 30 % at any spp).
bool bias_near_target(const BudgetChoice& ch, double target) {
    return std::any_of(ch.candidates.begin(), ch.candidates.end(), [&](const BudgetCandidate& o) {
        const double b = std::sqrt(o.bias2);
        return o.integrator == IntegratorKind::Whitted && b >= 0.5 * target && b <= 1.5 * target;
    });
}

// What settling Whitted's bias could save for an error target: the least
// time of the path tracers that meet it less Whitted's least with its bias
// two standard errors down (0 where even that does not meet the target;
// infinite where no path tracer meets it).
double whitted_saving(const BudgetChoice& ch, double target) {
    double path = std::numeric_limits<double>::infinity(), whitted = path;
    for (const BudgetCandidate& o : ch.candidates) {
        if (o.integrator != IntegratorKind::Whitted) {
            if (o.meets) path = std::min(path, o.predicted_seconds);
            continue;
        }
        const double room = target * target - std::max(0.0, o.bias2_measured - 2.0 * o.bias2_se);
        if (!(room > 0.0)) continue;
        const double spp = std::clamp(std::ceil(o.variance / room), 1.0, double(max_budget_spp));
        whitted = std::min(whitted, spp * o.work_per_spp * ch.seconds_per_work);
    }
    if (std::isinf(path)) return path;
    return std::isinf(whitted) ? 0.0 : std::max(0.0, path - whitted);
}

}  // namespace

std::string method_text(const BudgetCandidate& c) {
    std::string s = c.integrator == IntegratorKind::Whitted ? "Whitted" : "path tracing";
    s += ", sobol, " + std::to_string(c.light_samples) + " light sample" + (c.light_samples == 1 ? "" : "s") + ", ";
    s += c.light_strategy == LightStrategy::SolidAngle ? "solid angle" : "area";
    return s;
}

BudgetChoice choose_by_budget(const Scene& scene, const SceneSettings& base, const BudgetSettings& budget,
                              const std::atomic<bool>* cancel) {
    RT_CHECK((budget.time > 0.0f) != (budget.error > 0.0f));
    RT_CHECK(budget.pilot_spp >= 2 && budget.pilot_spp % 2 == 0 && budget.pilot_pixels >= 1);
    BudgetChoice out;
    out.settings = base;

    // The candidates: each integrator with 1 and 4 light samples by either
    // strategy, and the scene file's own method (its starting point). The
    // strategy places area lights' samples alone, and light samples are
    // taken of area lights and the environment alone: without them, the
    // variants are one method (the file's), whose pilots would only cost
    // (a point light's scene paid 4 times its pilots' time, the
    // environment-lit materials twice).
    const std::vector<LightStrategy> all_strategies{LightStrategy::SolidAngle, LightStrategy::Area};
    const std::vector<int> all_counts{1, 4};
    const bool strategies = !scene.area_lights.empty(), counts = strategies || scene.environment != nullptr;
    const std::vector<LightStrategy> strategy_list = strategies ? all_strategies : std::vector{base.light_strategy};
    const std::vector<int> count_list = counts ? all_counts : std::vector{base.light_samples};
    // Each of those renders the pixels the variants it stands for would
    // have (at most): Whitted's bias is measured against the path tracers'
    // pilots together, with as many samples as where the variants differ.
    const int merged = int(all_strategies.size() * all_counts.size() / (strategy_list.size() * count_list.size()));
    const std::vector<glm::ivec2> patches =
        pilot_patches(base.width, base.height, budget.pilot_pixels * merged, base.seed);
    for (const IntegratorKind kind : {IntegratorKind::Path, IntegratorKind::Whitted})
        for (const int ls : count_list)
            for (const LightStrategy st : strategy_list) {
                BudgetCandidate c;
                c.integrator = kind;
                c.light_samples = ls;
                c.light_strategy = st;
                c.own = kind == base.integrator && ls == base.light_samples && st == base.light_strategy;
                out.candidates.push_back(c);
            }
    if (std::none_of(out.candidates.begin(), out.candidates.end(), [](const BudgetCandidate& c) { return c.own; })) {
        BudgetCandidate c;
        c.integrator = base.integrator;
        c.light_samples = base.light_samples;
        c.light_strategy = base.light_strategy;
        c.own = true;
        out.candidates.push_back(c);
    }
    // A fixed cost scale applies to counts of work; a build without
    // counters (RT_STATS=0) measures its work in seconds, which it keeps.
    const double fixed_scale = RT_STATS ? budget.seconds_per_work : 0.0;
    // One round of pilots: every candidate over patches [from, to).
    std::vector<Pilot> pilots(out.candidates.size());
    auto round = [&](std::size_t from, std::size_t to) {
        const std::vector<glm::ivec2> part(patches.begin() + std::ptrdiff_t(from),
                                           patches.begin() + std::ptrdiff_t(to));
        double work = 0.0, seconds = 0.0;
        for (std::size_t k = 0; k < out.candidates.size(); ++k) {
            const BudgetCandidate& c = out.candidates[k];
            RenderSettings p = base;
            p.spp = budget.pilot_spp;
            // Sobol', as the render: two independent streams measure its
            // variance at pilot_spp samples, which is far below independent
            // samples' where bright emitters' edges dominate (original-next:
            // 13 times). One stream's even and odd halves would overstate it
            // (different strata), and with the truth's variance overstated
            // the bias came out low: cornell 27 % where a reference shows 37 %.
            p.sampler = SamplerKind::Sobol;
            p.noise = 0.0f;
            p.integrator = c.integrator;
            p.light_samples = c.light_samples;
            p.light_strategy = c.light_strategy;
            // Independent pilots (the bias estimate needs them apart), and
            // each round's samples apart from the other's.
            p.seed = hash(base.seed, 0xb0d6e7ull + k + 1000u * from);
            const Pilot pl = run_pilot(scene, p, part, cancel);
            work += pl.work;
            seconds += pl.seconds;
            append(pilots[k], pl);
        }
        out.pilot_seconds += seconds;
        // What the round cost: seconds, or the fixed scale's (deterministic) figure.
        return fixed_scale > 0.0 ? work * fixed_scale : seconds;
    };
    // What errors are relative to: the image's mean radiance, from the
    // whole image at a quarter of its size and 4 samples (path tracing).
    // The pilots' patches may hold a small bright light more or less often
    // than the image does: on cornell at 0.3 s their 256 pixels' mean made
    // the predicted error 2.3 % where 50 % came out.
    RenderSettings whole = base;
    whole.width = std::max(1, base.width / 4);
    whole.height = std::max(1, base.height / 4);
    whole.integrator = IntegratorKind::Path;
    whole.sampler = SamplerKind::Sobol;
    whole.spp = 4;
    whole.noise = 0.0f;
    whole.light_samples = 1;
    whole.seed = hash(base.seed, 0x3ea7ull);
    const auto t_whole = std::chrono::steady_clock::now();
    const RenderResult quarter = render(scene, whole, {}, cancel);
    if (quarter.cancelled) throw Cancelled();
    out.pilot_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_whole).count();
    const double m = mean_of(quarter.image.pixels);
    out.mean = m;
    const double norm = m > 0.0 ? 1.0 / (m * m) : 0.0;

    const std::size_t first =
        std::min(patches.size(), std::size_t(std::max(1, budget.pilot_first / (pilot_patch * pilot_patch))));
    const double spent = round(0, first), patch_cost = spent / double(first);
    std::size_t more = patches.size() - first;
    // The second round: what pilot_share of the budget holds after the
    // first, for a time; for a target, pilot_share of the render time the
    // first round predicts (planned_seconds). On first at
    // 128 x 128, every pilot pixel had taken twice the 2 spp render's time.
    if (budget.error > 0.0f) choose(out, pilots, budget, norm, fixed_scale);
    double planned =
        budget.time > 0.0f ? double(budget.time) : planned_seconds(out, double(budget.error), budget.pilot_spp);
    // Where Whitted's bias is near an error target, every pilot pixel, to
    // settle it, unless they cost more than Whitted could save: then
    // Whitted is out (default at 0.3, whose Whitted's bias is 30.3 %: every
    // pilot pixel took 0.1 s, where the path tracer's whole render takes
    // 0.12 s). What is lost so is at most what the pilots would have cost.
    if (budget.error > 0.0f && bias_near_target(out, double(budget.error))) {
        if (patch_cost * double(more) < whitted_saving(out, double(budget.error)))
            planned = std::numeric_limits<double>::infinity();
        else
            out.whitted_out = true;
    }
    const double room = double(budget.pilot_share) * planned - spent;
    const double fits = patch_cost > 0.0 ? std::floor(room / patch_cost) : double(more);  // room may be infinite
    more = std::size_t(std::clamp(fits, 0.0, double(more)));
    if (more > 0) round(first, first + more);
    if (budget.time > 0.0f || more > 0 || out.whitted_out)
        choose(out, pilots, budget, norm, fixed_scale);  // else chosen above
    return out;
}

namespace {

// Whitted's squared bias over the whole image, its render w against a path
// tracer's t at the same pixels, in patches of pilot_patch^2 pixels (none
// counted in an image too small for one). A pixel's variance is its
// image's mean, from the witness: unbiased for the patches' sum. paired: t's
// two streams cover every pixel, and the product of their differences from
// w takes the place of t's variance (PatchBias::add_pair): on glass, where
// a few caustic pixels make most of the path tracer's variance, its witness
// put Whitted's bias at 36 % where it is 94 % (4 x 4 patches); the product
// at 76 % to 110 % (seeds 1 to 6).
PatchBias image_bias(const Witnessed& w, const Witnessed& t, bool paired) {
    const int width = t.s.p[0].width, height = t.s.p[0].height;
    const glm::dvec3 var_w = w.channel_variance(), var_t = paired ? glm::dvec3(0.0) : t.channel_variance();
    const double q = double(pilot_patch * pilot_patch);
    PatchBias b;
    for (int y0 = 0; y0 + pilot_patch <= height; y0 += pilot_patch)
        for (int x0 = 0; x0 + pilot_patch <= width; x0 += pilot_patch)
            for (int ch = 0; ch < 3; ++ch) {
                double sw = 0.0, ta = 0.0, tb = 0.0;
                for (int y = y0; y < y0 + pilot_patch; ++y)
                    for (int x = x0; x < x0 + pilot_patch; ++x) {
                        const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
                        sw += w.pixel_mean(i, ch);
                        ta += t.s.pixel(0, i, ch);
                        if (paired) tb += t.s.pixel(1, i, ch);
                    }
                if (paired)
                    b.add_pair(sw, ta, tb, q * var_w[ch], q);
                else
                    b.add(sw, ta, q * var_w[ch], q * var_t[ch], q);
            }
    return b;
}

// The measured render: what it says of the method rendering and the time.
struct Measured {
    std::size_t method;  // the candidate rendering
    double variance;     // its variance of one sample, as the pilots' (relative to choice.mean^2)
    // A path tracer's trial over the whole image (-1: none): that candidate's
    // variance of one sample there, as variance's, at most the pilots'.
    std::size_t tried = std::numeric_limits<std::size_t>::max();
    double tried_variance = -1.0;
    double rate;     // its seconds per sample per pixel (the witness's included)
    int samples;     // its samples per pixel so far
    double left;     // a time budget's seconds left
    double target2;  // an error target's square, relative to choice.mean^2
    // The measured rate against the pilots' cost of candidate c.
    double cost_scale(const BudgetChoice& ch, const BudgetCandidate& c) const {
        return rate / (c.work_per_spp * ch.seconds_per_work);
    }
};

// The candidate predicted best once the render has measured one, every cost
// scaled by the measured rate. Its miss scales the variances of the
// measured method's integrator: light paths their pilots' samples missed.
// (The witness is a sample of the image, as the pilots' patches are: what
// the patches missed cannot be told apart from what the samples missed.)
struct Rechosen {
    std::size_t method;  // the candidate predicted best
    double figure;       // its predicted error in the time left (a time) or seconds to the target; < 0: none
};
Rechosen rechoose(const BudgetChoice& choice, const Measured& m, bool by_time) {
    const BudgetCandidate& c = choice.candidates[m.method];
    const double scale = m.variance / c.variance, cost_scale = m.cost_scale(choice, c);
    std::size_t best = m.method;
    double best_figure = -1.0;
    for (std::size_t k = 0; k < choice.candidates.size(); ++k) {
        const BudgetCandidate& o = choice.candidates[k];
        const bool self = k == m.method;
        // Never to Whitted here: its bias is measured against the path-traced
        // pilots, and a miss shows the pilots missed light (on glass they
        // put it at 29 % where 100 % came out). Whitted goes on trial instead
        // (plan_trial), its bias measured against the render's image.
        if (!self && o.integrator == IntegratorKind::Whitted) continue;
        const double pilots = o.integrator == c.integrator ? o.variance * scale : o.variance;
        const double var = self ? m.variance : k == m.tried ? std::min(pilots, m.tried_variance) : pilots;
        const double per_spp = self ? m.rate : o.work_per_spp * choice.seconds_per_work * cost_scale;
        const double kept = self ? double(m.samples) : 0.0;  // its own samples stay
        double figure = 0.0;                                 // error for a time, seconds for a target
        if (by_time) {
            const double spp = kept + m.left / per_spp;
            if (spp < 2.0) continue;
            figure = std::sqrt(o.bias2 + var / spp);
        } else {
            const double room = m.target2 - o.bias2;
            if (!(room > 0.0)) continue;
            figure = std::max(0.0, var / room - kept) * per_spp;
        }
        if (best_figure < 0.0 || figure < best_figure) {
            best = k;
            best_figure = figure;
        }
    }
    return {best, best_figure};
}

// The candidate of the other integrator with the least variance times
// cost by the pilots; choice.candidates.size() for none.
std::size_t most_efficient(const BudgetChoice& choice, IntegratorKind kind) {
    std::size_t best = choice.candidates.size();
    for (std::size_t k = 0; k < choice.candidates.size(); ++k) {
        const BudgetCandidate& o = choice.candidates[k];
        if (o.integrator != kind) continue;
        if (best == choice.candidates.size() ||
            o.variance * o.work_per_spp < choice.candidates[best].variance * choice.candidates[best].work_per_spp)
            best = k;
    }
    return best;
}

// A trial at the check: the other integrator's best candidate renders the
// same image, and Whitted's bias is measured between the two.
struct TrialPlan {
    std::size_t method;  // the candidate on trial; choice.candidates.size() for no trial
    int samples;         // its samples per pixel
};

// - A path tracer that missed (and no other path tracer is predicted
//   better): Whitted on trial at the render's samples, where its pilots'
//   bias (a floor: they missed light) and variance could still beat
//   path_figure (the path tracer's prediction, as rechoose's) after the
//   trial.
// - Whitted, from its first pass: a path tracer on trial at 2 samples per
//   pixel, where that costs at most trial_share of the time left and
//   trial_cost more predicted error (a time), or trial_share of the time
//   so far and the pilots' time to the target; nothing else checks the
//   bias the pilots measured (glass: 29 %, where Whitted's error is 100 %).
//   A trial of 2 path-traced samples in 0.28 s on original-next left
//   Whitted 12 spp where 16 had given 0.59 (0.80 came out). Where its
//   estimate meets an error target (verify), always: it stops there.
constexpr double trial_cost = 1.05, trial_share = 0.1;
TrialPlan plan_trial(const BudgetChoice& choice, const Measured& m, double path_figure, bool missed, bool by_time,
                     bool verify) {
    const BudgetCandidate& c = choice.candidates[m.method];
    const std::size_t none = choice.candidates.size();
    const double cost_scale = m.cost_scale(choice, c);
    if (c.integrator == IntegratorKind::Whitted) {
        const std::size_t k = most_efficient(choice, IntegratorKind::Path);
        if (k == none) return {none, 0};
        const double trial = 2.0 * choice.candidates[k].work_per_spp * choice.seconds_per_work * cost_scale;
        const TrialPlan yes{k, 2}, no{none, 0};
        if (verify) return yes;
        if (by_time) {
            if (trial > trial_share * m.left) return no;
            auto error = [&](double left) { return std::sqrt(c.bias2 + c.variance / (m.samples + left / m.rate)); };
            return error(m.left - trial) <= trial_cost * error(m.left) ? yes : no;
        }
        const double room = m.target2 - c.bias2;
        const double to_go = room > 0.0 ? std::max(0.0, c.variance / room - double(m.samples)) * m.rate : 0.0;
        return trial <= trial_share * (to_go + double(m.samples) * m.rate) ? yes : no;
    }
    const std::size_t k = most_efficient(choice, IntegratorKind::Whitted);
    if (!missed || k == none || !(path_figure >= 0.0)) return {none, 0};
    const BudgetCandidate& o = choice.candidates[k];
    const double per_spp = o.work_per_spp * choice.seconds_per_work * cost_scale, var = o.variance;
    const double trial = double(m.samples) * per_spp;
    const TrialPlan yes{k, m.samples};
    if (by_time) {
        if (trial >= m.left) return {none, 0};
        const double spp = double(m.samples) + (m.left - trial) / per_spp;
        return std::sqrt(o.bias2 + var / spp) < path_figure ? yes : TrialPlan{none, 0};
    }
    const double room = m.target2 - o.bias2;
    if (!(room > 0.0)) return {none, 0};
    return trial + std::max(0.0, var / room - double(m.samples)) * per_spp < path_figure ? yes : TrialPlan{none, 0};
}

// A time budget's last pass, from d samples per pixel (a power of two)
// toward d (1 + f), f < 1: share > 0 where d more samples at that share of
// the pixels (each pixel then at a power of two) are predicted better than
// f d more at every pixel, and factor, the variance that leaves against
// d's. Sobol' (shuffled and padded, Burley 2020) gains little between
// powers of two and can lose: original-next's Whitted at 16, 20 and 24 spp
// gave 0.396, 0.448 and 0.397 (pbrt-v4 rounds its Sobol' samplers' counts
// up to powers of two). With the variance of a pixel's mean falling as
// n^-a (variance_rate), f d more at every pixel leave (1 + f^(2-a)) /
// (1 + f)^2 of d's variance (their own is (1 / f)^a times d's, weighed
// f / (1 + f)); d more at a share f, 1 - f (1 - 2^-a). At Whitted's 1.5
// the share wins at every f; at a path tracer's 1, every pixel.
struct LastPass {
    double share = 0.0;   // the pixels' share to double; 0: every pixel, f d more
    double factor = 1.0;  // the variance after it against d's (where share > 0)
};
LastPass last_pass(IntegratorKind kind, double f) {
    if (!(f > 0.0) || f >= 1.0) return {};
    const double a = variance_rate(kind);
    const double every = (1.0 + std::pow(f, 2.0 - a)) / ((1.0 + f) * (1.0 + f));
    const double share = 1.0 - f * (1.0 - std::exp2(-a));
    return share < every ? LastPass{f, share} : LastPass{};
}

}  // namespace

BudgetRender render_to_budget(const Scene& scene, const BudgetChoice& choice, const BudgetSettings& budget,
                              double deadline, int max_spp, const TileCallback& on_tile,
                              const std::atomic<bool>* cancel) {
    const bool by_time = budget.time > 0.0f;
    RT_CHECK(by_time != (budget.error > 0.0f) && max_spp >= 2 && progressive(choice.settings.sampler));
    BudgetRender out;
    // The clock: a fixed cost scale's (budget.seconds_per_work, as the
    // pilots') makes it the work counted so far at that scale, so a time
    // budget's passes are the seed's (tests); else the wall clock.
    const double fixed_scale = RT_STATS ? budget.seconds_per_work : 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        const RayStats& st = out.result.stats;
        return fixed_scale > 0.0 ? double(st.box_tests + st.object_tests + st.rays()) * fixed_scale
                                 : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    // The witness pixels: witness_share of the image, at least pilot_first
    // (all of a small image), one per cell of a jittered grid.
    const int width = choice.settings.width, height = choice.settings.height;
    const double pixels = double(width) * double(height);
    const int wanted =
        int(std::min(pixels, std::max(double(budget.pilot_first), double(budget.witness_share) * pixels)));
    std::vector<std::uint8_t> mask(std::size_t(width) * std::size_t(height), 0);
    std::vector<std::size_t> witness;
    for (const glm::ivec2& c : pilot_patches(width, height, wanted, hash(choice.settings.seed, 0x776974ull), 1)) {
        const std::size_t i = std::size_t(c.y) * std::size_t(width) + std::size_t(c.x);  // one per cell: no repeat
        witness.push_back(i);
        mask[i] = 1;
    }
    PassState on_witness;
    on_witness.active = &mask;
    auto render_of = [&](const BudgetCandidate& c) {
        RenderSettings s = choice.settings;
        s.integrator = c.integrator;
        s.light_samples = c.light_samples;
        s.light_strategy = c.light_strategy;
        s.spp = max_spp;
        return Witnessed(s, on_witness, witness);
    };
    out.method = choice.chosen;
    Witnessed s = render_of(choice.candidates[out.method]);
    double started = 0.0;  // when the method rendering began
    // A trial's seconds since then, which are not the method's: counted in
    // its rate they halved materials' Whitted samples predicted at the
    // check (figure 1.36 where 1.0 came out) and cut its last pass short.
    double lost = 0.0;
    auto own_seconds = [&](double at) { return at - started - lost; };
    // The most samples: max_spp, for an error target max_spp times the
    // plan of the method rendering over the first one's (the caller's
    // bound is a multiple of the pilots' plan: after glass's Whitted, whose
    // plan was 1 spp, its path tracer stopped at 8 with 2.4 times the
    // target).
    int most = max_spp;
    const double first_plan = std::max(1.0, double(choice.settings.spp));
    auto bound_for = [&](double plan) {
        return int(std::clamp(std::ceil(double(max_spp) * plan / first_plan), double(max_spp), double(max_budget_spp)));
    };
    // The first pass: for a time, 2 samples where the plan holds 4 or more
    // (a Whitted render's trial comes after it: after a pass of 1 it came
    // later, with less time left, and glass kept Whitted in 3 of 5 runs at
    // its own 0.6 s, 2.45 times the oracle's error), else 1; for a target,
    // the largest power of two within a quarter of the plan (the check
    // below wants a power of two; a plan of 32 spp or more has it at the
    // pilots' samples or more).
    auto first_of = [&](double plan) {
        if (by_time) return plan >= 4.0 ? 2 : 1;
        return int(std::bit_floor(unsigned(std::clamp(plan / 4.0, 1.0, double(most)))));
    };
    int next = first_of(double(choice.settings.spp));
    // The rendering method's squared bias (relative to choice.mean^2): the
    // pilots', or what a trial measured.
    double method_bias2 = choice.candidates[out.method].bias2;
    // What a path tracer's trial (out.tried) measured of its variance
    // (Measured::tried); < 0: none.
    double trial_variance = -1.0;
    bool checked = false, tried = false, cancelled = false;  // tried: a trial weighed (out.tried_at: one ran)
    std::vector<std::uint8_t> doubled;                       // the pixels a last pass at a share doubles (last_pass)
    // An error target's heavy pixels (below), where the witness's stream runs too.
    std::vector<std::size_t> heavy;
    std::vector<std::uint8_t> is_heavy(mask.size(), 0);
    const double target = double(budget.error);
    // Another method takes over at `at` samples per pixel (after a miss at
    // the check, or a trial), its bias the pilots' (a trial's is the
    // caller's to set, and its streams), planned at `plan` spp for a target.
    auto switch_to = [&](std::size_t k, bool missed, int at, double predicted, double plan) {
        out.switched = true;
        out.missed = missed;
        out.missed_at = at;
        out.missed_estimate = out.estimate;
        out.missed_predicted = predicted;
        out.method = k;
        method_bias2 = choice.candidates[k].bias2;
        if (!by_time) most = bound_for(plan);
    };
    while (true) {
        if (!s.add_image(next, scene, out.result.stats, on_tile, cancel)) {
            cancelled = true;
            break;
        }
        if (by_time && next == 1 && elapsed() >= deadline) break;  // the time held 1 sample per pixel
        if (!s.s.add(1, next, scene, out.result.stats, on_tile, cancel)) {
            cancelled = true;
            break;
        }
        const int done = next;
        const BudgetCandidate& c = choice.candidates[out.method];
        // Relative to a path-traced image's own mean: the pilots' patches
        // may hold a small bright light more or less often than the image
        // does (on cornell their mean put the estimate at 0.30 where the
        // error was 0.46). A Whitted image's mean is low by its bias, so
        // relative to the choice's path-traced mean (against its own,
        // default's at 200 spp was estimated 37 % where 30 % came out).
        // An error target's heavy pixels: each pass, the image's n / 256
        // heaviest by its halves join them, their witness samples caught up.
        // A few pixels (a bright light's edge seen directly) can make most
        // of the variance, which a witness of 1 pixel in 32 misses: on
        // original-next at 128 x 128, Whitted's estimate at 8 spp was 48 %
        // where 84 % came out.
        const bool with_heavy = !by_time && c.integrator == IntegratorKind::Whitted;
        if (with_heavy) {
            std::vector<std::uint8_t> fresh(is_heavy.size(), 0);
            bool any = false;
            for (const std::size_t i : s.heaviest(is_heavy.size() / 256)) {
                if (is_heavy[i]) continue;
                is_heavy[i] = 1;
                heavy.push_back(i);
                if (mask[i]) continue;  // a witness pixel: its samples are there
                fresh[i] = mask[i] = 1;
                any = true;
            }
            if (any) {
                PassState up;
                up.active = &fresh;
                // (Not a pass of the image: no tiles for the progress line.)
                const RenderResult r =
                    render_samples(scene, s.s.p[1], 0, done, s.s.sums[1], nullptr, {}, cancel, {}, up);
                out.result.stats += r.stats;
                if (r.cancelled) {
                    cancelled = true;
                    break;
                }
            }
        }
        const double var = with_heavy ? s.variance_heavy(heavy, is_heavy) : s.variance();
        const double m = c.integrator == IntegratorKind::Whitted && choice.mean > 0.0 ? choice.mean : s.mean();
        const double conv = m > 0.0 ? choice.mean * choice.mean / (m * m) : 0.0;
        const double bias2 = method_bias2 * conv, rel_var = m > 0.0 ? var / (m * m) : 0.0;
        out.estimate = std::sqrt(bias2 + rel_var);
        out.met = !by_time && out.estimate <= target;
        // An error target's Whitted render stops only after its trial, the
        // one check of the pilots' bias, from 2 samples: glass at 0.6 stopped
        // at Whitted's first sample, its estimate 56 % counting the pilots'
        // bias of 27 %, where 116 % came out (its bias is 100 %).
        const bool unverified = out.met && c.integrator == IntegratorKind::Whitted && out.tried_at == 0;
        if (unverified && done < 2) {
            next = 2;
            continue;
        }
        if (!unverified && (out.met || done >= most)) break;
        const double predicted = std::sqrt((method_bias2 + c.variance / double(done)) * conv);
        // Once, at a power of two, a pilot stream's samples (pilot_spp / 2)
        // or more: the pilots measured streams of that many, so there the
        // prediction is theirs; Sobol's variance falls faster than 1 /
        // samples between powers of two, so below that count the prediction
        // is low by design (original-next's Whitted at 2 spp: 397 % where 19
        // % was predicted, and 15 % came out at 46 spp), and between powers
        // of two it is low too (12 spp on the plane: twice the error). At
        // the pilots' whole count (8), default's path tracer at its own 0.13
        // s stopped at 6 spp unchecked: 0.38, where Whitted gives 0.32.
        const bool check_now = !checked && 2 * done >= budget.pilot_spp && std::has_single_bit(unsigned(done)) &&
                               predicted > 0.0 && c.variance > 0.0 && conv > 0.0;
        // A trial, once: Whitted's bias checked by a path tracer from its
        // first pass of 2 samples or more (against 1 Whitted sample, the
        // bias was lost in the noise on cornell at 16 x 16: 0 where it is 32
        // %); a path tracer's miss at the check tries Whitted.
        const bool whitted_trial = c.integrator == IntegratorKind::Whitted && done >= 2;
        // Once; and where a Whitted render for a target, its trial refused
        // for its cost at its first pass, meets the target later.
        const bool may_try = (!tried || unverified) && conv > 0.0 && m > 0.0;
        const Measured now = check_now || (may_try && whitted_trial)
                                 ? Measured{.method = out.method,
                                            .variance = rel_var * double(done) / conv,
                                            .tried = trial_variance >= 0.0 ? out.tried : choice.candidates.size(),
                                            .tried_variance = trial_variance,
                                            .rate = own_seconds(elapsed()) / double(done),
                                            .samples = done,
                                            .left = deadline - elapsed(),
                                            .target2 = target * target / conv}
                                 : Measured{};
        bool missed = false;
        Rechosen again{out.method, -1.0};
        if (check_now) {
            checked = true;
            missed = out.estimate > double(budget.switch_factor) * predicted;
            again = rechoose(choice, now, by_time);
            // A Whitted render re-chooses wherever its estimate is over the
            // prediction: its variance and a path tracer's per unit time
            // can be close (materials: 81 at 1 unit against 30 at 2.6), and
            // heavy tails put its pilots' figure at 40 where the check
            // measured 94 (1.48 times the error), under the factor; the
            // samples so far count for it (rechoose keeps them).
            const bool whitted_over = c.integrator == IntegratorKind::Whitted && out.estimate > predicted;
            if ((missed || whitted_over) && again.method != out.method) {
                const BudgetCandidate& n = choice.candidates[again.method];
                const double room = now.target2 - n.bias2, plan = room > 0.0 ? n.variance / room : 2.0;
                switch_to(again.method, missed, done, predicted, plan);
                out.rechose = !missed;
                s = render_of(choice.candidates[again.method]);
                started = elapsed();
                lost = 0.0;
                next = first_of(plan);
                continue;
            }
            // An error target's bound follows the plan the check measured,
            // as a switch's does: materials' path tracer, planned at 6 spp
            // from a first round of pilots that missed its rare bright
            // paths, stopped unmet at its bound of 48 where it measured 79 %.
            const double room = now.target2 - c.bias2;
            if (!by_time && room > 0.0) most = std::max(most, bound_for(now.variance / room));
        }
        if (may_try && (whitted_trial || (check_now && missed))) {
            tried = true;
            const TrialPlan plan = plan_trial(choice, now, again.figure, missed, by_time, unverified);
            if (plan.method < choice.candidates.size()) {
                const BudgetCandidate& o = choice.candidates[plan.method];
                const double t_start = elapsed();
                const bool whitted_on_trial = o.integrator == IntegratorKind::Whitted;
                Witnessed t = render_of(o);
                // A path tracer on trial renders both its streams at every
                // pixel, half its samples each: two independent images of
                // the truth, whose differences from Whitted's multiply to
                // its squared bias (image_bias, paired). Then its witness
                // goes on at the witness pixels alone.
                const int per_stream = whitted_on_trial ? plan.samples : std::max(1, plan.samples / 2);
                if (!whitted_on_trial) t.s.pass[1] = PassState{};
                if (!t.s.add(0, per_stream, scene, out.result.stats, on_tile, cancel) ||
                    !t.s.add(1, per_stream, scene, out.result.stats, on_tile, cancel)) {
                    cancelled = true;
                    break;
                }
                t.s.pass[1] = on_witness;
                // Each method's figures relative to this render's mean, as the estimate.
                // The trial's cost per sample is plan_trial's (the pilots' cost
                // scaled by the render's measured rate): a trial of a few
                // samples is too short to time (on a 16 x 16 plane the
                // render's rate came out 1.1 to 2 times the trial's in thirty
                // runs, where the counts say 1.48), and with counters the
                // decision is then the seed's.
                const double at = elapsed(), left = deadline - at;
                const double trial_rate = o.work_per_spp * choice.seconds_per_work * now.cost_scale(choice, c);
                const PatchBias pb = whitted_on_trial ? image_bias(t, s, false) : image_bias(s, t, true);
                // Into Whitted, its bias two standard errors up; out of it, as counted.
                const double wb2 = pb.count == 0 ? -1.0 : (whitted_on_trial ? pb.upper() : pb.counted()) / (m * m);
                const double tv = t.variance(), tm = t.mean();
                // The trial's variance of one sample: Whitted's measured; a
                // path tracer's, the pilots' figure or what its streams
                // measured over the whole image, whichever is less. At 1 or
                // 2 samples a stream, Sobol' is at its worst (its rate is
                // above the pilots' where they hold: original-next 29 against
                // 16), but every pixel counts, where the pilots' patches
                // hold a share: on materials, 4,608 pixels put a path
                // tracer's at 16 to 61 over eight seeds (about 30 in long
                // renders), and Whitted was kept at its check at 1.06 times
                // a path tracer's error. Before the check (Whitted's first
                // pass), Whitted's pilots' variance stands: Sobol's at 1 or
                // 2 samples is above its rate.
                if (!whitted_on_trial) {
                    trial_variance = t.whole_variance() * double(per_stream) / (m * m) / conv;
                    out.trial_variance = o.variance > 0.0 ? trial_variance / o.variance : -1.0;
                }
                const double t_var = whitted_on_trial ? tv * double(plan.samples) / (m * m)
                                                      : std::min(o.variance, trial_variance) * conv;
                const double t_b2 = whitted_on_trial ? wb2 : 0.0, c_b2 = whitted_on_trial ? 0.0 : wb2;
                const double c_var = check_now ? rel_var * double(done) : c.variance * conv, c_rate = now.rate;
                // error in the time left (a time; at most `most` samples) or
                // seconds to the target of a method at spp samples so far.
                auto figure = [&](double b2, double var, double spp, double rate) {
                    if (by_time) return std::sqrt(b2 + var / std::min(double(most), spp + std::max(0.0, left) / rate));
                    const double room = target * target - b2;
                    return room > 0.0 ? std::max(0.0, var / room - spp) * rate : -1.0;
                };
                const double mine = figure(c_b2, c_var, double(done), c_rate);
                const double theirs = figure(t_b2, t_var, double(plan.samples), trial_rate);
                // Said relative to the path tracer's mean, the truth's.
                const double truth_mean = whitted_on_trial ? m : tm;
                out.trial_bias = wb2 >= 0.0 && truth_mean > 0.0 ? std::sqrt(wb2) * m / truth_mean : -1.0;
                out.tried = plan.method;
                out.tried_at = done;
                if (wb2 >= 0.0 && theirs >= 0.0 && (mine < 0.0 || theirs < mine)) {
                    // (theirs >= 0: for a target, room > 0)
                    const double room = target * target - t_b2;
                    switch_to(plan.method, missed, done, predicted, by_time ? 0.0 : t_var / room);
                    method_bias2 = t_b2 / conv;
                    started = t_start;
                    lost = 0.0;
                    s = std::move(t);
                    s.halves = false;  // its first samples ran without their halves
                    // Its samples stay: the next pass as any method's at this count.
                    const int d = per_stream;
                    out.estimate = std::sqrt(t_b2 + t_var / double(d));
                    if (by_time) {
                        next = samples_in_time(d, std::min(most, 2 * d), own_seconds(elapsed()), deadline - elapsed());
                        if (next <= d) break;
                    } else {
                        out.met = out.estimate <= target;
                        if (out.met) break;
                        next = int(
                            std::clamp(std::ceil(1.05 * t_var / room), double(d + 1), double(std::min(2 * d, most))));
                    }
                    continue;
                }
                lost += at - t_start;  // kept: the trial's time is not the method's
                // A Whitted kept: its bias at least what the trial counted.
                if (!whitted_on_trial && wb2 >= 0.0) {
                    method_bias2 = std::max(method_bias2, wb2 / conv);
                    out.estimate = std::sqrt(method_bias2 * conv + rel_var);
                    out.met = !by_time && out.estimate <= target;
                }
            }
        }
        if (out.met || done >= most) break;  // an error target's Whitted render, verified
        if (by_time) {
            // The last pass takes what the time left holds at the rate so far.
            const double now = elapsed();
            next = samples_in_time(done, std::min(most, 2 * done), own_seconds(now), deadline - now);
            if (next <= done) break;
            const LastPass last = std::has_single_bit(unsigned(done)) && 2 * done <= most
                                      ? last_pass(c.integrator, double(next - done) / double(done))
                                      : LastPass{};
            if (last.share > 0.0) {
                // The share's pixels by a hash of the seed and the pixel:
                // a scatter, not a band of less noise.
                doubled.assign(s.s.sums[0].pixels.size(), 0);
                std::size_t count = 0;
                for (std::size_t i = 0; i < doubled.size(); ++i) {
                    doubled[i] = double(hash(choice.settings.seed, 0xd0b1ull + i) >> 11) * 0x1p-53 < last.share;
                    count += doubled[i];
                }
                if (!s.add_at_share(doubled, scene, out.result.stats, on_tile, cancel)) cancelled = true;
                out.doubled_share = double(count) / double(doubled.size());
                out.result.samples.resize(doubled.size());  // each pixel's count, as adaptive sampling's
                for (std::size_t i = 0; i < doubled.size(); ++i) out.result.samples[i] = std::uint32_t(s.samples_at(i));
                out.estimate = std::sqrt(method_bias2 * conv + rel_var * last.factor);
                break;
            }
        } else {
            // The variance falls as 1 / samples (Sobol' at least as fast).
            const double room = target * target - method_bias2 * conv;
            const double need = room > 0.0 ? std::ceil(1.05 * double(done) * rel_var / room) : 2.0 * done;
            next = int(std::clamp(need, double(done + 1), double(std::min(2 * done, most))));
        }
    }
    out.result.cancelled = cancelled;
    out.most = most;
    out.samples = s.samples();
    out.result.image = s.image();
    out.result.seconds = elapsed();
    return out;
}

std::string switch_line(const BudgetChoice& ch, const BudgetRender& r, const BudgetSettings& budget) {
    // Where a path tracer's trial measured less variance than its pilots.
    std::string capped;
    if (r.trial_variance >= 0.0 && r.trial_variance < 1.0) {
        char b[96];
        std::snprintf(b, sizeof b, "the path tracer's variance over the whole image %.2g times its pilots'",
                      r.trial_variance);
        capped = b;
    }
    if (!r.switched && r.trial_bias >= 0.0) {
        const BudgetCandidate &kept = ch.candidates[r.method], &tried = ch.candidates[r.tried];
        const BudgetCandidate& w = kept.integrator == IntegratorKind::Whitted ? kept : tried;
        return "kept " + method_text(kept) + " after a trial of " + method_text(tried) + " at " +
               std::to_string(r.tried_at) + " spp: Whitted's bias against the path tracer's image " +
               percent(r.trial_bias) + " (the pilots': " + percent(std::sqrt(std::max(0.0, w.bias2))) + ")" +
               (capped.empty() ? "" : "; " + capped);
    }
    if (!r.switched) return {};
    char factor[16];
    std::snprintf(factor, sizeof factor, "%g", double(budget.switch_factor));
    const BudgetCandidate &from = ch.candidates[ch.chosen], &to = ch.candidates[r.method];
    std::string s = "switched from " + method_text(from) + " to " + method_text(to) + " after " +
                    std::to_string(r.missed_at) + " spp: ";
    if (r.missed)
        s += "its estimated error " + percent(r.missed_estimate) + " was more than " + factor + " times the pilots' " +
             percent(r.missed_predicted) + ", and ";
    else if (r.rechose)
        s += "its estimated error " + percent(r.missed_estimate) + " was over the pilots' " +
             percent(r.missed_predicted) + " (a Whitted render chooses again at any excess)" +
             (capped.empty() || r.method != r.tried
                  ? ""
                  : "; on trial at " + std::to_string(r.tried_at) + " spp, " + capped) +
             ", and ";
    else
        s += "on trial, Whitted's bias against the path tracer's image was " + percent(r.trial_bias) +
             " where the pilots had put it at " + percent(std::sqrt(std::max(0.0, from.bias2))) +
             (capped.empty() ? "" : ", " + capped) + ", and ";
    s += method_text(to) + " was predicted " +
         (budget.time > 0.0f ? "more accurate in the time left" : "faster to the target");
    if (r.missed && r.trial_bias >= 0.0 && to.integrator == IntegratorKind::Whitted)
        s += " (on trial: its bias against the render's image " + percent(r.trial_bias) + ")";
    return s;
}

std::string choice_line(const BudgetChoice& ch, const BudgetSettings& budget) {
    const BudgetCandidate& c = ch.candidates[ch.chosen];
    std::string s = method_text(c) + ", " + std::to_string(c.spp) + " spp: estimated error " +
                    percent(c.predicted_error) + " at " + seconds_text(c.predicted_seconds + ch.pilot_seconds) +
                    " (pilots " + seconds_text(ch.pilot_seconds) + ")";
    // What the other integrator's best would have given, or Whitted's bias.
    double whitted_bias = -1.0;
    for (const BudgetCandidate& o : ch.candidates)
        if (o.integrator == IntegratorKind::Whitted)
            whitted_bias = std::max(whitted_bias, std::sqrt(std::max(0.0, o.bias2_measured)));
    if (whitted_bias >= 0.0) s += "; Whitted's bias here is " + percent(whitted_bias);
    if (ch.too_small)
        s += "; the budget of " + seconds_text(budget.time) + " leaves no time after the pilots: 1 sample per pixel";
    if (ch.whitted_out)
        s += "; Whitted's bias is near the target, and settling it would cost more than Whitted could save: "
             "not weighed";
    if (ch.unmet) s += "; no method reaches " + percent(budget.error) + " within 65536 spp: the least error instead";
    return s;
}

std::string explain_text(const BudgetChoice& ch, const BudgetSettings& budget) {
    std::string s = "candidates (pilots of " + std::to_string(ch.candidates.empty() ? 0 : budget.pilot_spp) +
                    " spp at " + std::to_string(ch.pilot_pixels) +
                    " pixels each; errors relative to the mean radiance; the scene's own method marked +):\n";
    char line[256];
    std::snprintf(line, sizeof line, "   %-50s %10s %18s %8s %7s %8s %8s\n", "method", "variance", "bias", "pilot s",
                  "spp", "error", "time");
    s += line;
    for (std::size_t k = 0; k < ch.candidates.size(); ++k) {
        const BudgetCandidate& c = ch.candidates[k];
        const std::string bias =
            c.integrator == IntegratorKind::Whitted
                ? percent(std::sqrt(std::max(0.0, c.bias2_measured))) + " (" + percent(std::sqrt(c.bias2)) + ")"
                : "0";
        std::snprintf(line, sizeof line, "%s%s%-50s %10.4g %18s %8.3f %7d %8s %8s\n", k == ch.chosen ? "*" : " ",
                      c.own ? "+" : " ", method_text(c).c_str(), c.variance, bias.c_str(), c.pilot_seconds, c.spp,
                      percent(c.predicted_error).c_str(), seconds_text(c.predicted_seconds).c_str());
        s += line;
    }
    s += "  (bias: as measured, and in brackets as counted: the estimate where it is a standard error above 0, at "
         "least the part of the mean difference 2 standard errors below it)\n";
    return s;
}

}  // namespace rt
