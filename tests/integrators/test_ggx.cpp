// The GGX microfacet model (integrators/ggx.h) against its defining
// integrals, computed here by quadrature: the normals' projected area is 1,
// the visible normals' density integrates to 1 for every view (the weak white
// furnace), sampling matches the density it reports (a chi-square test over
// the hemisphere, as pbrt-v4 and Mitsuba 3 test their BSDFs), the BRDF is
// reciprocal, and a white rough conductor keeps less energy than 1 and just
// what the single-scattering integral says: under a uniform sky in both
// integrators, to within their noise.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "helpers.h"
#include "integrators/ggx.h"
#include "integrators/integrator.h"
#include "integrators/testing.h"

using namespace rt;

namespace {

using test::pi;

glm::vec3 from_angles(double theta, double phi) {
    return {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta))};
}

// The integral over the upper hemisphere of g(w), in theta = atan(alpha x)
// (x in [0, inf) through x = s / (1 - s)) so that the quadrature's points
// crowd where the lobe of width alpha is, and phi; midpoint rule.
template <class G>
double hemisphere(float alpha, int ns, int nphi, G g) {
    double sum = 0.0;
    for (int i = 0; i < ns; ++i) {
        const double s = (i + 0.5) / ns, x = s / (1 - s), dx = 1.0 / ((1 - s) * (1 - s)) / ns;
        const double theta = std::atan(alpha * x), dtheta = alpha / (1 + alpha * alpha * x * x) * dx;
        for (int j = 0; j < nphi; ++j) {
            const double phi = 2 * pi * (j + 0.5) / nphi;
            sum += g(from_angles(theta, phi)) * std::sin(theta) * dtheta * (2 * pi / nphi);
        }
    }
    return sum;
}

// Pearson's chi-square of counts got against expected counts want, the
// cells expecting fewer than 5 pooled into one (dropped, with their samples
// checked to be few, when the pool itself expects fewer than 5); dof: the
// cells counted less one.
double chi_square(const std::vector<double>& want, const std::vector<double>& got, int& dof) {
    double chi2 = 0.0, pool_want = 0.0, pool_got = 0.0;
    dof = -1;
    for (std::size_t c = 0; c < want.size(); ++c) {
        if (want[c] < 5.0) {
            pool_want += want[c];
            pool_got += got[c];
            continue;
        }
        chi2 += (got[c] - want[c]) * (got[c] - want[c]) / want[c];
        ++dof;
    }
    if (pool_want >= 5.0) {
        chi2 += (pool_got - pool_want) * (pool_got - pool_want) / pool_want;
        ++dof;
    } else {
        EXPECT_LT(pool_got, 30.0) << "samples where the density says almost none";
    }
    return chi2;
}

const float roughnesses[] = {0.1f, 0.3f, 0.5f, 0.75f, 1.0f};
const float incidences[] = {0.0f, 30.0f, 60.0f, 80.0f, 89.0f};  // degrees from the normal

glm::vec3 view_at(float degrees) { return from_angles(degrees * pi / 180.0, 0.3); }

}  // namespace

TEST(Ggx, NormalsProjectOntoUnitArea) {
    for (const float r : roughnesses) {
        const float alpha = ggx::alpha_of(r);
        const double area = hemisphere(alpha, 4000, 1, [&](const glm::vec3& h) { return ggx::D(h, alpha) * h.z; });
        EXPECT_NEAR(area, 1.0, 1e-3) << "roughness " << r;
    }
}

// G1(wo) max(0, wo . h) D(h) / wo.z integrates to 1 over h: the visible
// projected area of the microsurface is the macro surface's, seen from any view.
TEST(Ggx, WeakWhiteFurnace) {
    for (const float r : roughnesses)
        for (const float deg : incidences) {
            const float alpha = ggx::alpha_of(r);
            const glm::vec3 wo = view_at(deg);
            const double total =
                hemisphere(alpha, 2000, 256, [&](const glm::vec3& h) { return ggx::visible_pdf(wo, h, alpha); });
            EXPECT_NEAR(total, 1.0, 2e-3) << "roughness " << r << ", incidence " << deg;
        }
}

TEST(Ggx, ConductorIsReciprocal) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const glm::vec3 tint(0.9f, 0.6f, 0.3f);
    for (int k = 0; k < 2000; ++k) {
        const glm::vec3 a = from_angles(std::acos(unit(rng)), 2 * pi * unit(rng));
        const glm::vec3 b = from_angles(std::acos(unit(rng)), 2 * pi * unit(rng));
        const float alpha = ggx::alpha_of(float(0.05 + 0.95 * unit(rng)));
        const glm::vec3 ab = ggx::conductor_f(a, b, alpha, tint), ba = ggx::conductor_f(b, a, alpha, tint);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(ab[c], ba[c], 2e-5f * std::max(1.0f, ab[c])) << k;
    }
}

// Chi-square of the sampled directions against the density conductor_pdf
// reports, on 24 x 48 cells of (s, phi), theta = atan(2 alpha s / (1 - s)):
// the cells crowd where a narrow lobe is. Cells of fewer than 5 expected
// samples are pooled, and the lost samples (below the surface) set against 1
// - the density's integral. Each sample's weight is also f cos / pdf.
TEST(Ggx, ConductorSamplingMatchesItsDensity) {
    constexpr int nt = 24, np = 48, sub = 8, samples = 400000;
    const glm::vec3 tint(1.0f);
    for (const float r : {0.3f, 0.6f, 1.0f})
        for (const float deg : {0.0f, 45.0f, 80.0f}) {
            const float alpha = ggx::alpha_of(r);
            const double a2 = 2.0 * alpha;
            const glm::vec3 wo = view_at(deg);
            std::vector<double> want(nt * np + 1, 0.0), got(nt * np + 1, 0.0);
            double inside = 0.0;
            for (int i = 0; i < nt; ++i)
                for (int j = 0; j < np; ++j) {
                    double cell = 0.0;  // midpoint rule in (s, phi), sub x sub points
                    for (int a = 0; a < sub; ++a)
                        for (int b = 0; b < sub; ++b) {
                            const double s = (i + (a + 0.5) / sub) / nt, x = s / (1 - s);
                            const double theta = std::atan(a2 * x);
                            const double dtheta = a2 / (1 + a2 * a2 * x * x) / ((1 - s) * (1 - s));
                            const double phi = 2 * pi * (j + (b + 0.5) / sub) / np;
                            cell += ggx::conductor_pdf(wo, from_angles(theta, phi), alpha) * std::sin(theta) * dtheta;
                        }
                    want[i * np + j] = cell * (1.0 / nt) * (2 * pi / np) / (sub * sub) * samples;
                    inside += want[i * np + j];
                }
            want[nt * np] = std::max(0.0, samples - inside);
            std::mt19937 rng(11);
            std::uniform_real_distribution<float> unit(0.0f, 1.0f);
            double worst_weight = 0.0;
            for (int k = 0; k < samples; ++k) {
                ggx::Sampled s;
                if (!ggx::conductor_sample(wo, alpha, tint, {unit(rng), unit(rng)}, s)) {
                    got[nt * np] += 1;
                    continue;
                }
                const double x = std::tan(std::acos(double(s.wi.z))) / a2;
                const int i = std::min(nt - 1, int(x / (1 + x) * nt));
                double phi = std::atan2(double(s.wi.y), double(s.wi.x));
                if (phi < 0) phi += 2 * pi;
                const int j = std::min(np - 1, int(phi / (2 * pi) * np));
                got[i * np + j] += 1;
                EXPECT_NEAR(s.pdf, ggx::conductor_pdf(wo, s.wi, alpha), 1e-3f * s.pdf);
                const float w = ggx::conductor_f(wo, s.wi, alpha, tint).x * s.wi.z / s.pdf;
                worst_weight = std::max(worst_weight, std::fabs(double(w - s.weight.x)) / s.weight.x);
            }
            EXPECT_LT(worst_weight, 1e-3) << "weight against f cos / pdf";
            int dof = 0;
            const double chi2 = chi_square(want, got, dof);
            // A chi-square of dof degrees of freedom exceeds dof + 6 sqrt(2 dof) with a chance near 1e-6.
            const double bound = dof + 6.0 * std::sqrt(2.0 * dof);
            std::printf("  roughness %.1f, incidence %2.0f: chi2 %.0f on %d dof (bound %.0f), lost %.4f\n", r, deg,
                        chi2, dof, bound, got[nt * np] / samples);
            EXPECT_LT(chi2, bound) << "roughness " << r << ", incidence " << deg;
        }
}

// The directional albedo E(wo) of a white rough conductor (F = 1), by
// quadrature of f cos and by the mean sampled weight, and its loss against
// 1: single scattering loses the light that meets a second microfacet or
// leaves below the surface, more for rougher surfaces, none as alpha goes to
// 0. At alpha = 1 D is 1 / pi and G2 = 2 cos_i / (1 + cos_i) at normal
// incidence, so E = the integral of mu / (1 + mu) over [0, 1] = 1 - ln 2.
double albedo(float alpha, const glm::vec3& wo) {
    return hemisphere(alpha, 600, 256,
                      [&](const glm::vec3& wi) { return ggx::conductor_f(wo, wi, alpha, glm::vec3(1.0f)).x * wi.z; });
}

TEST(Ggx, WhiteConductorLosesOnlyTheSingleScatteringShare) {
    double last = 1.0;
    for (const float r : roughnesses) {
        const float alpha = ggx::alpha_of(r);
        const glm::vec3 wo = view_at(0.0f);
        const double e = albedo(alpha, wo);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        double sum = 0.0, sum2 = 0.0;
        const int n = 200000;
        for (int k = 0; k < n; ++k) {
            ggx::Sampled s;
            const double w =
                ggx::conductor_sample(wo, alpha, glm::vec3(1.0f), {unit(rng), unit(rng)}, s) ? s.weight.x : 0.0;
            sum += w;
            sum2 += w * w;
        }
        const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
        std::printf("  roughness %.2f: albedo at normal incidence %.5f (quadrature), %.5f +- %.5f (sampled)\n", r, e,
                    mean, se);
        EXPECT_NEAR(mean, e, 4.0 * se + 1e-4);
        EXPECT_LT(e, 1.0);
        EXPECT_LE(e, last + 1e-6) << "rougher keeps less";
        last = e;
        if (r == 1.0f) {
            EXPECT_NEAR(e, 1.0 - std::log(2.0), 2e-4);
            EXPECT_NEAR(mean, 1.0 - std::log(2.0), 4.0 * se);
        }
    }
    EXPECT_GT(albedo(ggx::alpha_of(0.1f), view_at(0.0f)), 0.999);
    for (const float deg : incidences) EXPECT_LT(albedo(1.0f, view_at(deg)), 1.0) << deg;
}

// A white rough metal sphere under a uniform sky of radiance 1 and nothing
// else: every pixel is the sphere's albedo toward the camera, which near the
// centre of an orthographic view is E at normal incidence. Both integrators,
// against the quadrature, within 4 standard errors of the image mean.
TEST(Ggx, RoughSphereUnderAUniformSkyInBothIntegrators) {
    for (const float r : {0.3f, 0.7f, 1.0f}) {
        const std::string text = R"(
[render]
width = 16
height = 16
spp = 64
background = [1, 1, 1]
[camera]
type = "orthographic"
position = [0, 0, -5]
look_at = [0, 0, 0]
view_height = 0.05
[materials]
metal = { type = "reflective", tint = [1, 1, 1], roughness = )" +
                                 std::to_string(r) + R"( }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "metal"
)";
        const double e = albedo(ggx::alpha_of(r), glm::vec3(0, 0, 1));
        for (const IntegratorKind kind : {IntegratorKind::Whitted, IntegratorKind::Path}) {
            test::Loaded s = test::scene_from(text);
            SceneSettings rs = s.render;
            rs.integrator = kind;
            s.prepare(rs);
            const RenderResult res = render(s, rs);
            double sum = 0.0, sum2 = 0.0;
            for (const glm::vec3& p : res.image.pixels) {
                sum += p.x;
                sum2 += double(p.x) * p.x;
                EXPECT_LE(p.y, 1.0f);
            }
            const double n = double(res.image.pixels.size());
            const double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
            std::printf("  roughness %.1f, %s: %.5f +- %.5f, quadrature %.5f\n", r,
                        kind == IntegratorKind::Path ? "path" : "Whitted", mean, se, e);
            EXPECT_NEAR(mean, e, 4.0 * se + 2e-3) << r;
        }
    }
}

// A point light over a rough metal plane, the sky black: what the camera ray
// sees is the highlight I f(wo, wi) cos_i / d^2 alone, in both integrators
// (no sampled ray finds anything else).
TEST(Ggx, PointLightHighlightInBothIntegrators) {
    const std::string text = R"(
[render]
width = 8
height = 8
spp = 4
[materials]
metal = { type = "reflective", tint = [0.9, 0.7, 0.4], roughness = 0.4 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "metal"
[[light]]
position = [1, 2, 0.5]
intensity = 30
color = [1, 1, 1]
)";
    test::Loaded s = test::scene_from(text);
    const glm::vec3 eye(-2.0f, 1.5f, -1.0f), p(0.2f, 0.0f, 0.3f);
    const Ray ray{eye, glm::normalize(p - eye)};
    const ggx::Local frame(glm::vec3(0, 1, 0));
    const glm::vec3 to = glm::vec3(1, 2, 0.5f) - p;
    const glm::vec3 wi = glm::normalize(to), wo = -ray.dir;
    const glm::vec3 want = 30.0f *
                           ggx::conductor_f(frame.to(wo), frame.to(wi), ggx::alpha_of(0.4f), {0.9f, 0.7f, 0.4f}) *
                           wi.y / glm::dot(to, to);
    for (const IntegratorKind kind : {IntegratorKind::Whitted, IntegratorKind::Path}) {
        RenderSettings rs = s.render;
        rs.integrator = kind;
        RayStats st;
        glm::vec3 got;
        const PathKey key{1, 0};
        make_integrator(s, rs)->radiance(&ray, &key, 1, &got, st);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-4f * want[c]) << c;
    }
}

// A rough metal floor under a rectangle light: MIS, light samples alone and
// bounce rays alone estimate the same radiance (each within 4 standard errors).
TEST(Ggx, RoughLightSamplesAndBounceRaysAgree) {
    const std::string text = R"(
[render]
spp = 1
[materials]
metal = { type = "reflective", tint = [1, 1, 1], roughness = 0.5 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "metal"
[[light]]
type = "rect"
corner = [-0.5, 1.5, -0.5]
edge1 = [1, 0, 0]
edge2 = [0, 0, 1]
radiance = 4
)";
    test::Loaded s = test::scene_from(text);
    for (int j = 0; j < 2; ++j)
        for (const float roughness : {0.2f, 0.5f, 1.0f}) {
            for (Material& m : s.materials)
                if (m.name == "metal") m.roughness = roughness;
            double mean[3], se[3];
            for (int which = 0; which < 3; ++which) {
                RenderSettings p = s.render;
                p.integrator = IntegratorKind::Path;
                p.max_bounces = 1;
                p.spp = 40000;
                const PathTracer path(s, p);
                // Seen where the mirror direction meets the light's centre (j = 0), and far off it.
                const Ray ray = j == 0 ? Ray{{0.6f, 1.5f, 0.02f}, glm::normalize(glm::vec3(-0.3f, -1.5f, -0.02f))}
                                       : Ray{{-1.2f, 1.0f, 0.1f}, glm::normalize(glm::vec3(1.3f, -1.0f, -0.1f))};
                double sum = 0.0, sum2 = 0.0;
                RayStats rs;
                for (int k = 0; k < p.spp; ++k) {
                    PathDebug d;
                    d.sampling = which == 0   ? PathSampling::Mis
                                 : which == 1 ? PathSampling::LightOnly
                                              : PathSampling::BounceOnly;
                    const double v = trace_path_debug(path, ray, PathKey{9, std::uint32_t(k)}, rs, d).x;
                    sum += v;
                    sum2 += v * v;
                }
                mean[which] = sum / p.spp;
                se[which] = std::sqrt(std::max(0.0, sum2 / p.spp - mean[which] * mean[which]) / p.spp);
            }
            std::printf("  %s, roughness %.1f: MIS %.5f +- %.5f, light only %.5f +- %.5f, bounce only %.5f +- %.5f\n",
                        j == 0 ? "specular" : "off-specular", roughness, mean[0], se[0], mean[1], se[1], mean[2],
                        se[2]);
            for (int which = 1; which < 3; ++which)
                EXPECT_NEAR(mean[which], mean[0], 4.0 * std::hypot(se[which], se[0])) << roughness << " " << which;
            EXPECT_GT(mean[0], 0.001);
        }
}

// Rough glass: the sampled directions, reflected and refracted, follow
// dielectric_pdf (chi-square over both hemispheres, each in the warped cells
// of the conductor's test about its own pole), each sample's weight is
// f |cos| / pdf, and the energy a facet keeps is 1 - single scattering's loss:
// below 1, and the mean weight equal to the quadrature of f |cos|.
TEST(Ggx, RoughGlassSamplingMatchesItsDensity) {
    constexpr int nt = 16, np = 32, sub = 8, samples = 300000;
    for (const float eta : {1.0f / 1.5f, 1.5f})
        for (const float r : {0.3f, 0.6f, 1.0f})
            for (const float deg : {0.0f, 45.0f, 80.0f}) {
                const float alpha = ggx::alpha_of(r);
                const double a2 = 2.0 * alpha;
                const glm::vec3 wo = view_at(deg);
                // Cells: hemisphere k (0 up, 1 down), i in the warped angle from its pole, j in phi.
                std::vector<double> want(2 * nt * np + 1, 0.0), got(2 * nt * np + 1, 0.0);
                double inside = 0.0, albedo_q = 0.0;
                for (int k = 0; k < 2; ++k)
                    for (int i = 0; i < nt; ++i)
                        for (int j = 0; j < np; ++j) {
                            double cell = 0.0, fc = 0.0;
                            for (int a = 0; a < sub; ++a)
                                for (int b = 0; b < sub; ++b) {
                                    const double s = (i + (a + 0.5) / sub) / nt, x = s / (1 - s);
                                    const double t = std::atan(a2 * x);
                                    const double dt = a2 / (1 + a2 * a2 * x * x) / ((1 - s) * (1 - s));
                                    const double phi = 2 * pi * (j + (b + 0.5) / sub) / np;
                                    const glm::vec3 wi = from_angles(k == 0 ? t : pi - t, phi);
                                    const double jac = std::sin(t) * dt;
                                    cell += ggx::dielectric_pdf(wo, wi, alpha, eta) * jac;
                                    fc += ggx::dielectric_f(wo, wi, alpha, eta) * std::fabs(wi.z) * jac;
                                }
                            const double norm = (1.0 / nt) * (2 * pi / np) / (sub * sub);
                            want[(k * nt + i) * np + j] = cell * norm * samples;
                            inside += want[(k * nt + i) * np + j];
                            albedo_q += fc * norm;
                        }
                want[2 * nt * np] = std::max(0.0, samples - inside);
                std::mt19937 rng(13);
                std::uniform_real_distribution<float> unit(0.0f, 1.0f);
                double worst = 0.0, sum = 0.0;
                for (int n = 0; n < samples; ++n) {
                    ggx::DielectricSampled s;
                    if (!ggx::dielectric_sample(wo, alpha, eta, {unit(rng), unit(rng)}, unit(rng), s)) {
                        got[2 * nt * np] += 1;
                        continue;
                    }
                    sum += s.weight;
                    const int k = s.wi.z > 0 ? 0 : 1;
                    const double x = std::tan(std::acos(std::fabs(double(s.wi.z)))) / a2;
                    const int i = std::min(nt - 1, int(x / (1 + x) * nt));
                    double phi = std::atan2(double(s.wi.y), double(s.wi.x));
                    if (phi < 0) phi += 2 * pi;
                    const int j = std::min(np - 1, int(phi / (2 * pi) * np));
                    got[(k * nt + i) * np + j] += 1;
                    const float w = ggx::dielectric_f(wo, s.wi, alpha, eta) * std::fabs(s.wi.z) / s.pdf;
                    worst = std::max(worst, std::fabs(double(w) - s.weight) / s.weight);
                    // To float rounding of the refracted direction (2e-3 seen at 45 degrees).
                    EXPECT_NEAR(s.pdf, ggx::dielectric_pdf(wo, s.wi, alpha, eta), 1e-2f * s.pdf);
                }
                EXPECT_LT(worst, 1e-2) << "weight against f |cos| / pdf";
                int dof = 0;
                const double chi2 = chi_square(want, got, dof);
                const double bound = dof + 6.0 * std::sqrt(2.0 * dof), mean = sum / samples;
                std::printf(
                    "  eta %.3f, roughness %.1f, incidence %2.0f: chi2 %.0f on %d dof (bound %.0f); kept %.4f "
                    "(quadrature %.4f)\n",
                    eta, r, deg, chi2, dof, bound, mean, albedo_q);
                EXPECT_LT(chi2, bound) << eta << " " << r << " " << deg;
                EXPECT_LE(mean, 1.0);
                EXPECT_NEAR(mean, albedo_q, 5e-3) << eta << " " << r << " " << deg;
            }
}

// A rough glass sphere under a uniform sky of 1, seen at its centre: smooth,
// every path leaves to the sky with weight 1 (the image is 1 exactly); rough,
// it keeps what single scattering keeps. The reference is a random walk
// written here, not the renderer: a ray enters at the sphere's near pole,
// each crossing or reflection drawn by dielectric_sample in the frame of the
// sphere's normal, its weights multiplied, until it leaves (the sky: 1) or is
// lost. Both integrators must match it within the noise.
double walk_through_sphere(float alpha, int paths) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    double kept = 0.0;
    for (int k = 0; k < paths; ++k) {
        glm::dvec3 p(0, 0, -1), d(0, 0, 1);
        bool inside = false;
        double w = 1.0;
        for (int bounce = 0; bounce < 64; ++bounce) {
            const glm::vec3 n = glm::vec3(inside ? -p : p);  // facing the ray
            const ggx::Local frame(glm::normalize(n));
            ggx::DielectricSampled s;
            if (!ggx::dielectric_sample(frame.to(glm::vec3(-d)), alpha, inside ? 1.5f : 1.0f / 1.5f,
                                        {unit(rng), unit(rng)}, unit(rng), s)) {
                w = 0.0;
                break;
            }
            w *= s.weight;
            d = glm::normalize(glm::dvec3(frame.from(s.wi)));
            if (!s.reflected) inside = !inside;
            if (!inside) break;                // out to the sky (a reflection outside leaves too: a sphere is convex)
            p = p - 2.0 * glm::dot(p, d) * d;  // the chord to the sphere's far side
        }
        kept += inside ? 0.0 : w;
    }
    return kept / paths;
}

TEST(Ggx, RoughGlassSphereUnderAUniformSkyKeepsWhatSingleScatteringKeeps) {
    for (const float r : {0.0f, 0.3f, 0.6f}) {
        const std::string text = R"(
[render]
width = 8
height = 8
spp = 256
max_depth = 64
background = [1, 1, 1]
[camera]
type = "orthographic"
position = [0, 0, -5]
look_at = [0, 0, 0]
view_height = 0.05
[materials]
glass = { type = "dielectric", ior = 1.5, roughness = )" +
                                 std::to_string(r) + R"( }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "glass"
)";
        const double walk = r > 0.0f ? walk_through_sphere(ggx::alpha_of(r), 200000) : 1.0;
        for (const IntegratorKind kind : {IntegratorKind::Whitted, IntegratorKind::Path}) {
            test::Loaded s = test::scene_from(text);
            SceneSettings rs = s.render;
            rs.integrator = kind;
            rs.roulette_from = 1000;
            s.prepare(rs);
            const RenderResult res = render(s, rs);
            double sum = 0.0, sum2 = 0.0;
            for (const glm::vec3& p : res.image.pixels) {
                sum += p.x;
                sum2 += double(p.x) * p.x;
            }
            const double n = double(res.image.pixels.size());
            const double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
            std::printf("  roughness %.1f, %s: %.5f +- %.5f; the walk %.5f\n", r,
                        kind == IntegratorKind::Path ? "path" : "Whitted", mean, se, walk);
            if (r == 0.0f) {
                EXPECT_NEAR(mean, 1.0, 1e-5);
                continue;
            }
            EXPECT_LT(mean, 1.0);
            EXPECT_NEAR(mean, walk, 4.0 * se + 2e-3) << r;
        }
    }
}
