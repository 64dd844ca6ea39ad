#pragma once
// The step every integrator takes along a ray, written once: the nearest hit,
// the absorption of the medium the ray travels in up to it (Beer-Lambert),
// and the surfaces that are no interface (a dielectric inside a medium of
// higher priority; Schmidt and Budge 2002), which the ray passes unbent.
// Whitted's trace and the path tracer take whole vertices (next_vertex);
// a shadow ray's transmittance, which passes every glass surface by its own
// rule, takes the segment's absorption (absorbed) and the emitter test.
#include <algorithm>
#include <cstdint>
#include <new>

#include <glm/vec3.hpp>

#include "base/platform.h"
#include "base/stats.h"
#include "integrators/dielectric.h"
#include "math/offset.h"
#include "math/ray.h"
#include "scene/scene.h"

namespace rt {

// The transmittance of media's current medium over [0, t) along a ray: 1
// outside every medium. t: the hit's distance, or the search bound on a miss.
RT_ALWAYS_INLINE bool absorbs(const Scene& scene, const Media& media, float t, glm::vec3& segment) {
    const int m = media.current();
    if (m < 0) return false;
    segment = transmittance(scene.materials[std::size_t(m)].absorption, t);
    return true;
}

// The light the object hit emits, or Object::no_light.
RT_ALWAYS_INLINE std::uint32_t emitter(const Scene& scene, const Hit& hit) {
    return scene.objects()[hit.object]->light;
}

struct Vertex {
    enum class Kind : std::uint8_t {
        Miss,     // nothing along the ray: the background
        Emitter,  // an area light's surface (light: which); it reflects nothing
        Surface,  // a surface that scatters: sp, and for glass its crossing
        Lost,     // more surfaces that are no interface than max_passes: treated as blocked
    };
    Kind kind = Kind::Miss;
    std::uint32_t light = Object::no_light;  // Emitter: the scene's area light
    // Written by next_vertex, not filled before (each is constructed in
    // place, the point as the shape returns it): a vertex step is a few
    // dozen instructions, and filling and copying these cost a fifth of them.
    union {
        Hit hit;
    };
    union {
        SurfacePoint sp;  // Emitter, Surface
    };
    union {
        Crossing crossing;  // Surface of a Dielectric material (only): the interface's indices, the media beyond
    };
    Vertex() {}  // NOLINT(modernize-use-equals-default): leaves hit, sp and crossing to next_vertex
};

// Most surfaces that are no interface one caller's passes may count (bad
// input, such as a stack of coincident glass, could repeat one forever).
constexpr int max_passes = 64;

// Follows ray, travelling in media, to its next vertex, written to v (a
// caller's, so that the shape's point is written once, in place); returns
// v.kind. through is multiplied by each medium's absorption on the way, and
// *weight (when given: Whitted's share of the pixel) by its largest channel.
// Surfaces that are no interface are passed, ray and media updated, each
// counted in passes; one more than max_passes makes the vertex Lost. first,
// when given, is ray's nearest hit already found (a packet's; a miss when
// !first->found()).
RT_ALWAYS_INLINE Vertex::Kind next_vertex(const Scene& scene, Ray& ray, Media& media, glm::vec3& through, float* weight,
                                          int& passes, RayStats& stats, Vertex& v, const Hit* first = nullptr) {
    for (;; ++passes) {
        bool found;
        if (first) {
            new (&v.hit) Hit(*first);
            found = v.hit.found();
            first = nullptr;
        } else {
            new (&v.hit) Hit{};
            found = scene.intersect(ray, v.hit, stats);
        }
        if (glm::vec3 segment; absorbs(scene, media, v.hit.t, segment)) {
            through *= segment;
            if (weight) *weight *= std::max(segment.x, std::max(segment.y, segment.z));
        }
        if (!found) return v.kind = Vertex::Kind::Miss;
        new (&v.sp) SurfacePoint(scene.surface(ray, v.hit));
        v.light = emitter(scene, v.hit);
        if (v.light != Object::no_light) return v.kind = Vertex::Kind::Emitter;
        if (scene.materials[v.sp.material].kind != MaterialKind::Dielectric) return v.kind = Vertex::Kind::Surface;
        const Crossing& c = *new (&v.crossing) Crossing(cross(scene.materials, media, v.sp));
        if (c.real) return v.kind = Vertex::Kind::Surface;
        if (passes >= max_passes) return v.kind = Vertex::Kind::Lost;
        ray.origin = offset_origin(v.sp.p, -v.sp.n, v.sp.err);  // on, unbent, past the surface
        media = c.after;
    }
}

}  // namespace rt
