#pragma once
// Per-thread counters, summed after the render. With RT_STATS=0 (the CMake
// option) the increments compile to nothing and every count reads 0.
#include <cstdint>

namespace rt {

struct RayStats {
    std::uint64_t camera = 0;        // primary rays
    std::uint64_t shadow = 0;        // shadow rays toward lights
    std::uint64_t bounce = 0;        // path tracing: bounce rays off diffuse surfaces (sampled directions)
    std::uint64_t reflection = 0;    // mirror rays (perfect reflections off mirrors and glass)
    std::uint64_t refraction = 0;    // transmitted rays (refractive materials)
    std::uint64_t box_tests = 0;     // ray/box tests in acceleration structures
    std::uint64_t object_tests = 0;  // ray/object tests

    std::uint64_t rays() const { return camera + shadow + bounce + reflection + refraction; }
    RayStats& operator+=(const RayStats& o) {
        camera += o.camera;
        shadow += o.shadow;
        bounce += o.bounce;
        reflection += o.reflection;
        refraction += o.refraction;
        box_tests += o.box_tests;
        object_tests += o.object_tests;
        return *this;
    }
};

#if RT_STATS
#define RT_COUNT(stats, field, n) ((stats).field += (n))
#else
#define RT_COUNT(stats, field, n) ((void)(stats), (void)(n))
#endif

}  // namespace rt
