#pragma once
// N rays by component, for the width-generic kernels (math/simd.h): the
// tree's boxes and the spheres' float test take a packet this way, built
// once per query.
#include <bit>

#include <glm/geometric.hpp>

#include "math/ray.h"
#include "math/simd.h"

namespace rt {

template <int N>
struct Rays {
    Vec3<N> o, d;  // origins, directions
    Float<N> oo;   // |origin|^2
    // Lane k from rays[k] when bit k of active is set; the other lanes copy
    // the first active one (never read, never garbage). active != 0.
    Rays(const Ray* rays, unsigned active) {
        const int first = std::countr_zero(active);
        const Ray* r[N];
        for (int k = 0; k < N; ++k) r[k] = &rays[(active >> k) & 1u ? k : first];
        o = Vec3<N>::from([&](int k) { return r[k]->origin; });
        d = Vec3<N>::from([&](int k) { return r[k]->dir; });
        oo = Float<N>::from([&](int k) { return glm::dot(r[k]->origin, r[k]->origin); });
    }
    explicit Rays(const Ray& r) : o(r.origin), d(r.dir), oo(glm::dot(r.origin, r.origin)) {}  // N = 1
};

}  // namespace rt
