// The width layer (math/simd.h) beside Google Highway on one kernel:
// sphere_candidates (geometry/sphere.h), 4096 rays in packets against each
// of 700 spheres, best of 5 runs of 60 passes. Ours is Float<4> as the
// renderer builds it; Highway's is the same arithmetic written with its
// operations, dispatched at run time to each target this CPU has (SSE4: 4
// lanes, AVX2: 8, AVX-512: 16). Every variant must find the same candidates.
// Built only when Highway is installed (Debian: libhwy-dev); not a
// dependency of the renderer (ARCHITECTURE.md says why).
// Usage: rtsimdpeer [CSV]   the figures, also written to CSV when given
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd_peer.cpp"
#include <hwy/foreach_target.h>
#include <hwy/highway.h>

#include <cstdint>
#include <cstdio>

HWY_BEFORE_NAMESPACE();
namespace bench {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// rays in SoA (count a multiple of the lanes); spheres cx, cy, cz, radius; returns candidates.
std::uint64_t Candidates(const float* ox, const float* oy, const float* oz, const float* dx, const float* dy,
                         const float* dz, const float* oo, const float* tmax, int rays, const float* cx,
                         const float* cy, const float* cz, const float* rad, int spheres) {
    const hn::ScalableTag<float> d;
    const size_t L = hn::Lanes(d);
    std::uint64_t count = 0;
    for (int s = 0; s < spheres; ++s) {
        const auto Cx = hn::Set(d, cx[s]), Cy = hn::Set(d, cy[s]), Cz = hn::Set(d, cz[s]);
        const float radius = rad[s], r2s = radius * radius;
        const float cc = cx[s] * cx[s] + cy[s] * cy[s] + cz[s] * cz[s];
        const auto r2 = hn::Set(d, r2s), rel = hn::Set(d, 1e-5f), zero = hn::Zero(d);
        for (size_t i = 0; i < size_t(rays); i += L) {
            const auto fx = hn::Sub(hn::LoadU(d, ox + i), Cx), fy = hn::Sub(hn::LoadU(d, oy + i), Cy),
                       fz = hn::Sub(hn::LoadU(d, oz + i), Cz);
            const auto b = hn::Add(hn::Add(hn::Mul(fx, hn::LoadU(d, dx + i)), hn::Mul(fy, hn::LoadU(d, dy + i))),
                                   hn::Mul(fz, hn::LoadU(d, dz + i)));
            const auto ff = hn::Add(hn::Add(hn::Mul(fx, fx), hn::Mul(fy, fy)), hn::Mul(fz, fz));
            const auto scale = hn::Add(hn::Add(hn::LoadU(d, oo + i), hn::Set(d, cc)), r2);
            const auto margin = hn::Mul(rel, scale);
            auto reject = hn::Lt(hn::Add(hn::Sub(r2, hn::Sub(ff, hn::Mul(b, b))), margin), zero);
            if (hn::AllTrue(d, reject)) continue;
            const auto c = hn::Sub(ff, r2);
            const auto outside = hn::Gt(c, margin);
            if (!hn::AllFalse(d, outside)) {
                const auto eb = hn::Mul(rel, hn::Sqrt(scale));
                const auto reach = hn::Mul(hn::Mul(hn::LoadU(d, tmax + i), hn::Add(hn::Sub(eb, b), hn::Set(d, radius))),
                                           hn::Set(d, 1.0001f));
                reject = hn::Or(reject, hn::And(outside, hn::Or(hn::Gt(b, eb), hn::Gt(hn::Sub(c, margin), reach))));
            }
            count += hn::CountTrue(d, hn::Not(reject));
        }
    }
    return count;
}

}  // namespace HWY_NAMESPACE
}  // namespace bench
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/sphere.h"
#include "math/rays.h"

namespace bench {
HWY_EXPORT(Candidates);
}

int main(int argc, char** argv) {
    const int R = 4096, S = 700, passes = 60;
    std::mt19937 g(1);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> ox(R), oy(R), oz(R), dx(R), dy(R), dz(R), oo(R), tm(R), cx(S), cy(S), cz(S), rad(S);
    for (int i = 0; i < R; ++i) {
        ox[i] = 0.1f * u(g), oy[i] = 1.0f + 0.1f * u(g), oz[i] = -10.0f;
        glm::vec3 dir = glm::normalize(glm::vec3(0.3f * u(g), 0.3f * u(g), 1.0f));
        dx[i] = dir.x, dy[i] = dir.y, dz[i] = dir.z;
        oo[i] = ox[i] * ox[i] + oy[i] * oy[i] + oz[i] * oz[i];
        tm[i] = INFINITY;
    }
    for (int s = 0; s < S; ++s)
        cx[s] = 3 * u(g), cy[s] = 1 + u(g), cz[s] = 5 * u(g) + 5, rad[s] = 0.05f + 0.1f * (u(g) + 1);
    auto time = [&](auto&& f) {
        std::uint64_t n = 0;
        double best = 1e30;
        for (int rep = 0; rep < 5; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            for (int p = 0; p < passes; ++p) n = f();
            best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        return std::pair{n, best / passes / (double(R) * S) * 1e9};
    };
    std::vector<rt::Rays<4>> packets;
    for (int i = 0; i < R; i += 4) {
        rt::Ray rr[4];
        for (int k = 0; k < 4; ++k) rr[k] = {{ox[i + k], oy[i + k], oz[i + k]}, {dx[i + k], dy[i + k], dz[i + k]}};
        packets.emplace_back(rr, 15u);
    }
    // Lanes set in a 4-bit mask (std::popcount calls libgcc at baseline x86-64).
    static const int bits4[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
    auto ours = [&] {
        std::uint64_t count = 0;
        for (int s = 0; s < S; ++s) {
            const glm::vec3 c(cx[s], cy[s], cz[s]);
            for (int i = 0; i < R / 4; ++i)
                count +=
                    bits4[rt::sphere_candidates<4>(c, rad[s], packets[std::size_t(i)], rt::Float<4>::load(&tm[4 * i]))
                              .bits()];
        }
        return count;
    };
    const auto a = time(ours);
    std::FILE* csv = argc > 1 ? std::fopen(argv[1], "w") : nullptr;
    if (argc > 1 && !csv) {
        std::fprintf(stderr, "rtsimdpeer: cannot write %s\n", argv[1]);
        return 1;
    }
    if (csv) std::fprintf(csv, "variant,lanes,candidates,ns_per_test,ratio_to_ours\n");
    if (csv) std::fprintf(csv, "ours Float<4>,4,%llu,%.4f,1.0000\n", (unsigned long long)a.first, a.second);
    std::printf("ours Float<4> (SSE): %llu candidates, %.3f ns per ray-sphere test\n", (unsigned long long)a.first,
                a.second);
    hwy::SetSupportedTargetsForTest(0);
    const std::int64_t supported = std::int64_t(hwy::SupportedTargets());
    for (std::int64_t t : {std::int64_t(HWY_SSE4), std::int64_t(HWY_AVX2), std::int64_t(HWY_AVX3)}) {
        if (!(supported & t)) continue;
        hwy::SetSupportedTargetsForTest(t);
        const auto h = time([&] {
            return HWY_DYNAMIC_DISPATCH(bench::Candidates)(ox.data(), oy.data(), oz.data(), dx.data(), dy.data(),
                                                           dz.data(), oo.data(), tm.data(), R, cx.data(), cy.data(),
                                                           cz.data(), rad.data(), S);
        });
        std::printf("Highway %-6s: %llu candidates, %.3f ns per ray-sphere test (%.2f of ours)\n", hwy::TargetName(t),
                    (unsigned long long)h.first, h.second, h.second / a.second);
        if (csv)
            std::fprintf(csv, "Highway %s,%d,%llu,%.4f,%.4f\n", hwy::TargetName(t),
                         t == HWY_SSE4   ? 4
                         : t == HWY_AVX2 ? 8
                                         : 16,
                         (unsigned long long)h.first, h.second, h.second / a.second);
        if (h.first != a.first) {
            std::fprintf(stderr, "rtsimdpeer: %s found other candidates than ours\n", hwy::TargetName(t));
            return 3;
        }
    }
    hwy::SetSupportedTargetsForTest(0);
    std::printf("Highway static target at these flags: %s\n", hwy::TargetName(HWY_STATIC_TARGET));
    if (csv) std::fclose(csv);
    return 0;
}
#endif
