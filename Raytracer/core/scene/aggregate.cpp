#include "scene/aggregate.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "base/platform.h"
#include "geometry/plane.h"
#include "geometry/sphere.h"
#include "scene/ray_log.h"

namespace rt {

// The recording build (scene/ray_log.h): every query appends itself to the
// log while one is set. The renderer's build expands RT_LOG_RAY to nothing.
#ifndef RT_RAY_LOG
#define RT_RAY_LOG 0
#endif
#if RT_RAY_LOG
namespace {
std::vector<LoggedRay>* ray_log = nullptr;
}  // namespace
void log_rays(std::vector<LoggedRay>* log) { ray_log = log; }
#define RT_LOG_RAY(ray, tmax, shadow) (ray_log ? ray_log->push_back({ray, tmax, shadow}) : void())
#else
#define RT_LOG_RAY(ray, tmax, shadow) ((void)0)
#endif

namespace {

constexpr int P = packet_width;  // lanes of a packet (math/simd.h)

// Keep the closer hit; equal distances go to the lower (object, primitive)
// index, so every structure and traversal order picks the same one.
inline bool before(float t, std::uint32_t object, std::uint32_t prim, const Hit& hit) {
    return t < hit.t || (t == hit.t && (object < hit.object || (object == hit.object && prim < hit.prim)));
}
inline void consider(Hit& hit, float t, std::uint32_t object, std::uint32_t prim) {
    if (before(t, object, prim, hit)) hit = {t, object, prim, 0.0f, 0.0f};
}
inline Vec3<P> load(const float (&v)[3][P]) {
    return {Float<P>::load(v[0]), Float<P>::load(v[1]), Float<P>::load(v[2])};
}
inline void consider(Hit& hit, const Hit& h, std::uint32_t object) {
    if (before(h.t, object, h.prim, hit)) hit = {h.t, object, h.prim, h.u, h.v};
}

}  // namespace

Aggregate::Aggregate(const std::vector<std::unique_ptr<Object>>& objects, const StructureSettings& params,
                     const ProgressFn& progress)
    : objects_(objects.data()) {
    const auto start = std::chrono::steady_clock::now();
    for (const auto& o : objects) o->prepare(params.bvh, progress);  // a mesh's own BVH, before its bounds are read

    // Which objects the tree holds. Unbounded ones (planes) never: a box of
    // infinities would enclose every node. In mix mode, neither do objects
    // wider than mix_fraction of the extent of all bounded objects: such a
    // box overlaps most of the tree and every ray would visit it anyway.
    Aabb all;
    for (const auto& o : objects)
        if (const Aabb b = o->bounds(); b.bounded()) all.expand(b);
    const float wide =
        params.mix_fraction * (all.empty() ? 0.0f : glm::max(all.extent().x, glm::max(all.extent().y, all.extent().z)));
    std::vector<Aabb> boxes;
    std::size_t entries = 0;
    for (const auto& o : objects) {
        const SphereList s = o->spheres();
        entries += s.spheres ? s.count : 1;
    }
    boxes.reserve(params.structure == Structure::None ? 0 : entries);
    // One entry per sphere (a set's spheres one by one) or other object.
    auto place = [&](const Aabb& b, const glm::vec3& center, float radius, std::uint32_t object, std::uint32_t prim) {
        const PackedSphere packed{center, radius, object, prim};
        bool in_tree = params.structure != Structure::None && b.bounded();
        if (in_tree && params.structure == Structure::Mix) {
            const glm::vec3 e = b.extent();
            in_tree = std::max(e.x, std::max(e.y, e.z)) <= wide;
        }
        if (in_tree) {
            tree_.push_back(packed);
            boxes.push_back(b);
        } else if (radius >= 0.0f) {
            direct_.push_back(packed);
            soa_.x.push_back(center.x);
            soa_.y.push_back(center.y);
            soa_.z.push_back(center.z);
            soa_.r2.push_back(radius * radius);
            soa_.cc.push_back(glm::dot(center, center) + radius * radius);
        } else if (const auto* plane = dynamic_cast<const Plane*>(objects[object].get())) {
            if (plane_count_ % P == 0) planes_.emplace_back();
            PlaneBlock& b = planes_.back();
            const int k = b.count = int(plane_count_++ % P) + 1;
            for (int lane = k - 1; lane < P; ++lane) {  // this lane and the spare ones after it
                b.object[lane] = object;
                for (int a = 0; a < 3; ++a) {
                    b.point[a][lane] = plane->point[a];
                    b.normal[a][lane] = plane->normal[a];
                }
            }
        } else {
            others_.push_back(object);
        }
    };
    for (std::uint32_t i = 0; i < objects.size(); ++i) {
        const Object& o = *objects[i];
        if (const SphereList s = o.spheres(); s.spheres) {
            for (std::uint32_t k = 0; k < s.count; ++k) {
                const glm::vec3 c = s.centers[k];
                place({c - glm::vec3(s.radius), c + glm::vec3(s.radius)}, c, s.radius, i, k);
            }
        } else {
            place(o.bounds(), glm::vec3(0.0f), -1.0f, i, 0);
        }
    }
    if (progress && boxes.size() >= (1u << 16)) progress("building the BVH", 0.0);
    bvh_ = Bvh(boxes, params.bvh, progress);
    boxes = {};  // freed before the reordering: the peak stays at the build's
    if constexpr (wide_single_rays) wide_ = WideBvh<packet_width>(bvh_);
    // Leaf order, so a leaf reads its objects from one contiguous run:
    // permuted in place, cycle by cycle (a copy would add 24 bytes a sphere to the peak).
    const std::vector<std::uint32_t>& order = bvh_.prims();
    std::vector<bool> done(tree_.size(), false);
    for (std::size_t start = 0; start < tree_.size(); ++start) {
        if (done[start]) continue;
        const PackedSphere first = tree_[start];
        std::size_t i = start;
        for (;;) {
            done[i] = true;
            const std::size_t from = order[i];
            if (from == start) break;
            tree_[i] = tree_[from];
            i = from;
        }
        tree_[i] = first;
    }
    build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::size_t Aggregate::structure_bytes() const {
    return bvh_.memory_bytes() + wide_.memory_bytes() + tree_.size() * sizeof(PackedSphere) +
           direct_.size() * (sizeof(PackedSphere) + 5 * sizeof(float));
}

template <class F>
bool Aggregate::for_each_candidate(const Ray& ray, const float& bound, F&& f) const {
    const std::size_t n = direct_.size();
    const glm::vec3 o = ray.origin, d = ray.dir;
    const float oo = glm::dot(o, o);
    const float *xs = soa_.x.data(), *ys = soa_.y.data(), *zs = soa_.z.data(), *r2 = soa_.r2.data(),
                *cc = soa_.cc.data();
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) {
        // The line test of sphere_candidate(), branch-free over a block (the
        // range test is left to the exact test: blocks serve the many small spheres).
        float slack[16];  // discriminant plus margin: a candidate unless < 0
        for (int k = 0; k < 16; ++k) {
            const float fx = o.x - xs[i + k], fy = o.y - ys[i + k], fz = o.z - zs[i + k];
            const float b = fx * d.x + fy * d.y + fz * d.z;
            const float ff = fx * fx + fy * fy + fz * fz;
            slack[k] = r2[i + k] - (ff - b * b) + 1e-5f * (oo + cc[i + k]);
        }
        for (int k = 0; k < 16; ++k)
            if (!(slack[k] < 0.0f) && f(i + k)) return true;
    }
    for (; i < n; ++i)
        if (sphere_candidate(direct_[i].center, direct_[i].radius, ray, tie_bound(bound)) && f(i)) return true;
    return false;
}

void Aggregate::intersect_direct(const Ray& ray, Hit& hit, RayStats& stats) const {
    RT_COUNT(stats, object_tests, direct_.size() + plane_count_ + others_.size());
    for_each_candidate(ray, hit.t, [&](std::size_t i) {
        float t;
        if (intersect_sphere_exact(direct_[i].center, direct_[i].radius, ray, tie_bound(hit.t), t))
            consider(hit, t, direct_[i].object, direct_[i].prim);
        return false;
    });
    intersect_others(ray, hit);
}

void Aggregate::intersect_others(const Ray& ray, Hit& hit) const {
    for (const PlaneBlock& b : planes_) {  // Plane::intersect, a block at a time
        const Float<P> t = plane_distance<P>(load(b.point), load(b.normal), ray);
        // Against the bound on entry: consider() rejects what a closer hit in the block rules out.
        for (unsigned m = ((t > Float<P>(0.0f)) & (t < Float<P>(tie_bound(hit.t)))).bits(); m; m &= m - 1) {
            const int k = std::countr_zero(m);
            consider(hit, t.lane(k), b.object[k], 0);
        }
    }
    for (std::uint32_t id : others_) {
        Hit h;
        h.t = tie_bound(hit.t);
        if (objects_[id]->intersect(ray, h)) consider(hit, h, id);
    }
}

RT_ALWAYS_INLINE bool Aggregate::occluded_others(const Ray& ray, float tmax, RayStats& stats) const {
    for (const PlaneBlock& b : planes_) {
        RT_COUNT(stats, object_tests, b.count);
        const Float<P> t = plane_distance<P>(load(b.point), load(b.normal), ray);
        if (((t > Float<P>(0.0f)) & (t < Float<P>(tmax))).bits()) return true;
    }
    for (std::uint32_t id : others_) {
        RT_COUNT(stats, object_tests, 1);
        if (objects_[id]->occluded(ray, tmax)) return true;
    }
    return false;
}

// The tree's leaf test for the closest hit: lowers hit.t to a hit within
// the tie bound of tmax.
inline void Aggregate::intersect_leaf(std::uint32_t i, const Ray& ray, float tmax, Hit& hit) const {
    const PackedSphere& p = tree_[i];
    if (p.radius >= 0.0f) {
        float t;
        if (intersect_sphere(p.center, p.radius, ray, tie_bound(tmax), t)) consider(hit, t, p.object, p.prim);
    } else {
        Hit h;
        h.t = tie_bound(tmax);
        if (objects_[p.object]->intersect(ray, h)) consider(hit, h, p.object);
    }
}

bool Aggregate::intersect(const Ray& ray, Hit& hit, RayStats& stats) const {
    RT_LOG_RAY(ray, hit.t, false);
    const std::uint32_t before = hit.object;
    intersect_direct(ray, hit, stats);
    if (bvh_.empty()) return hit.object != before;
    // Bvh::traverse's leaf contract, which the wide tree shares.
    auto leaf = [&](std::uint32_t i, float& tmax) {
        const float bound = tmax;
        intersect_leaf(i, ray, tmax, hit);
        tmax = hit.t;
        return tmax < bound;
    };
    float tmax = hit.t;
    if constexpr (wide_single_rays)
        wide_.traverse<false>(ray, tmax, leaf, stats);
    else
        bvh_.traverse<false>(ray, tmax, leaf, stats);
    return hit.object != before;
}

void Aggregate::intersect_direct_packet(const Ray* rays, const Rays<P>& r, Hit* hits, unsigned active,
                                        RayStats& stats) const {
    // Few direct spheres (the huge walls of a mix structure): each tested
    // against the four rays at once. Many (no structure): ray by ray, where
    // the blocked line test over the arrays serves better.
    if (direct_.size() <= 16) {
        RT_COUNT(stats, object_tests, lane_count(active) * (direct_.size() + plane_count_ + others_.size()));
        for (std::size_t i = 0; i < direct_.size(); ++i) {
            const Float<P> b = Float<P>::from([&](int k) { return tie_bound(hits[k].t); });
            for (unsigned m = sphere_candidates<P>(direct_[i].center, direct_[i].radius, r, b).bits() & active; m;
                 m &= m - 1) {
                const int k = std::countr_zero(m);
                float t;
                if (intersect_sphere_exact(direct_[i].center, direct_[i].radius, rays[k], tie_bound(hits[k].t), t))
                    consider(hits[k], t, direct_[i].object, direct_[i].prim);
            }
        }
        for (unsigned m = active; m; m &= m - 1) intersect_others(rays[std::countr_zero(m)], hits[std::countr_zero(m)]);
        return;
    }
    for (unsigned m = active; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        intersect_direct(rays[k], hits[k], stats);
    }
}

unsigned Aggregate::occluded_direct_packet(const Ray* rays, const Rays<P>& r, const float* tmax, unsigned active,
                                           RayStats& stats) const {
    unsigned blocked = 0;
    if (direct_.size() <= 16) {
        const Float<P> bound = Float<P>::from([&](int k) { return tmax[k]; });
        std::size_t tested[P];
        for (std::size_t& n : tested) n = direct_.size();
        for (std::size_t i = 0; i < direct_.size() && (active & ~blocked); ++i) {
            unsigned m =
                sphere_candidates<P>(direct_[i].center, direct_[i].radius, r, bound).bits() & active & ~blocked;
            if (m) m &= ~sphere_leaving(direct_[i].center, direct_[i].radius, r, m);
            for (; m; m &= m - 1) {
                const int k = std::countr_zero(m);
                float t;
                if (intersect_sphere_exact(direct_[i].center, direct_[i].radius, rays[k], tmax[k], t)) {
                    blocked |= 1u << k;
                    tested[k] = i + 1;
                }
            }
        }
        for (unsigned m = active; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            RT_COUNT(stats, object_tests, tested[k]);
            if (!((blocked >> k) & 1u) && occluded_others(rays[k], tmax[k], stats)) blocked |= 1u << k;
        }
        return blocked;
    }
    for (unsigned m = active; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        if (occluded_direct(rays[k], tmax[k], stats)) blocked |= 1u << k;
    }
    return blocked;
}

unsigned Aggregate::intersect_packet(const Ray* rays, Hit* hits, unsigned active, RayStats& stats) const {
    // One or two lanes go ray by ray: a packet so empty costs more than the
    // rays alone (measured: docs/benchmarks.md, "Figures behind the code").
    if (lane_count(active) <= 2) {
        unsigned found = 0;
        for (unsigned m = active; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            if (intersect(rays[k], hits[k], stats)) found |= 1u << k;
        }
        return found;
    }
    std::uint32_t before[P];
    float tmax[P];
    for (int k = 0; k < P; ++k) {
        before[k] = hits[k].object;
        if ((active >> k) & 1u) RT_LOG_RAY(rays[k], hits[k].t, false);
    }
    const Rays<P> r(rays, active);
    intersect_direct_packet(rays, r, hits, active, stats);
    for (int k = 0; k < P; ++k) tmax[k] = hits[k].t;
    bvh_.traverse_packet<false>(
        r, tmax, active,
        [&](std::uint32_t i, unsigned lanes) {
            const PackedSphere& p = tree_[i];
            unsigned closer = 0;
            // A sphere's float test for the packet's lanes at once; the exact test
            // for the lanes it keeps.
            if (p.radius >= 0.0f) {
                const Float<P> b = Float<P>::from([&](int k) { return tie_bound(tmax[k]); });
                for (unsigned m = lanes & sphere_candidates<P>(p.center, p.radius, r, b).bits(); m; m &= m - 1) {
                    const int k = std::countr_zero(m);
                    float t;
                    if (intersect_sphere_exact(p.center, p.radius, rays[k], tie_bound(tmax[k]), t)) {
                        consider(hits[k], t, p.object, p.prim);
                        if (hits[k].t < tmax[k]) {
                            closer |= 1u << k;
                            tmax[k] = hits[k].t;
                        }
                    }
                }
                return closer;
            }
            for (; lanes; lanes &= lanes - 1) {
                const int k = std::countr_zero(lanes);
                intersect_leaf(i, rays[k], tmax[k], hits[k]);
                if (hits[k].t < tmax[k]) {
                    closer |= 1u << k;
                    tmax[k] = hits[k].t;
                }
            }
            return closer;
        },
        stats);
    unsigned found = 0;
    for (int k = 0; k < P; ++k)
        if ((active >> k) & 1u && hits[k].object != before[k]) found |= 1u << k;
    return found;
}

bool Aggregate::occluded_direct(const Ray& ray, float tmax, RayStats& stats) const {
    // Counted as if tested one by one up to the first blocker.
    std::size_t tested = direct_.size();
    const bool blocked = for_each_candidate(ray, tmax, [&](std::size_t i) {
        float t;
        if (!intersect_sphere_exact(direct_[i].center, direct_[i].radius, ray, tmax, t)) return false;
        tested = i + 1;
        return true;
    });
    RT_COUNT(stats, object_tests, tested);
    return blocked || occluded_others(ray, tmax, stats);
}

inline bool Aggregate::occluded_leaf(std::uint32_t i, const Ray& ray, float tmax) const {
    const PackedSphere& p = tree_[i];
    if (p.radius < 0.0f) return objects_[p.object]->occluded(ray, tmax);
    float t;
    return intersect_sphere(p.center, p.radius, ray, tmax, t);
}

bool Aggregate::occluded(const Ray& ray, float tmax, RayStats& stats) const {
    RT_LOG_RAY(ray, tmax, true);
    if (occluded_direct(ray, tmax, stats)) return true;
    auto leaf = [&](std::uint32_t i, float&) { return occluded_leaf(i, ray, tmax); };
    float bound = tmax;  // any-hit never lowers it
    if constexpr (wide_single_rays)
        return wide_.traverse<true>(ray, bound, leaf, stats);
    else
        return bvh_.traverse<true>(ray, bound, leaf, stats);
}

unsigned Aggregate::occluded_packet(const Ray* rays, const float* tmax, unsigned active, RayStats& stats) const {
    if (lane_count(active) <= 2) {  // as intersect_packet
        unsigned blocked = 0;
        for (unsigned m = active; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            if (occluded(rays[k], tmax[k], stats)) blocked |= 1u << k;
        }
        return blocked;
    }
    float bound[P];
    for (int k = 0; k < P; ++k) {
        bound[k] = tmax[k];
        if ((active >> k) & 1u) RT_LOG_RAY(rays[k], tmax[k], true);
    }
    const Rays<P> r(rays, active);
    const unsigned blocked = occluded_direct_packet(rays, r, tmax, active, stats);
    // The bound is the shadow ray's length: any-hit never lowers it.
    const Float<P> b = Float<P>::from([&](int k) { return bound[k]; });
    return blocked |
           bvh_.traverse_packet<true>(
               r, bound, active & ~blocked,
               [&](std::uint32_t i, unsigned lanes) {
                   const PackedSphere& p = tree_[i];
                   unsigned hit = 0;
                   if (p.radius >= 0.0f) {  // the float test for all lanes at once, the exact one for those it keeps
                       for (unsigned m = lanes & sphere_candidates<P>(p.center, p.radius, r, b).bits(); m; m &= m - 1) {
                           const int k = std::countr_zero(m);
                           float t;
                           if (intersect_sphere_exact(p.center, p.radius, rays[k], bound[k], t)) hit |= 1u << k;
                       }
                       return hit;
                   }
                   for (; lanes; lanes &= lanes - 1) {
                       const int k = std::countr_zero(lanes);
                       if (occluded_leaf(i, rays[k], bound[k])) hit |= 1u << k;
                   }
                   return hit;
               },
               stats);
}

}  // namespace rt
