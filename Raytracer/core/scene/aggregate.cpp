#include "scene/aggregate.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "geometry/sphere.h"

namespace rt {

namespace {

// Keep the closer hit; equal distances go to the lower (object, primitive)
// index, so every structure and traversal order picks the same one.
inline bool before(float t, std::uint32_t object, std::uint32_t prim, const Hit& hit) {
    return t < hit.t || (t == hit.t && (object < hit.object || (object == hit.object && prim < hit.prim)));
}
inline void consider(Hit& hit, float t, std::uint32_t object, std::uint32_t prim) {
    if (before(t, object, prim, hit)) hit = {t, object, prim, 0.0f, 0.0f};
}
inline void consider(Hit& hit, const Hit& h, std::uint32_t object) {
    if (before(h.t, object, h.prim, hit)) hit = {h.t, object, h.prim, h.u, h.v};
}

}  // namespace

Aggregate::Aggregate(const std::vector<std::unique_ptr<Object>>& objects, const StructureParams& params,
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
    const float wide = params.mix_fraction * (all.empty() ? 0.0f : glm::max(all.extent().x, glm::max(all.extent().y, all.extent().z)));
    std::vector<Aabb> boxes;
    std::size_t entries = 0;
    for (const auto& o : objects) entries += std::max<std::size_t>(1, o->spheres().count);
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
        } else {
            others_.push_back(object);
        }
    };
    for (std::uint32_t i = 0; i < objects.size(); ++i) {
        const Object& o = *objects[i];
        if (const SphereList s = o.spheres(); s.count > 0) {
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
    return bvh_.memory_bytes() + tree_.size() * sizeof(PackedSphere) + direct_.size() * (sizeof(PackedSphere) + 5 * sizeof(float));
}

template <class F>
bool Aggregate::for_each_candidate(const Ray& ray, const float& bound, F&& f) const {
    const std::size_t n = direct_.size();
    const glm::vec3 o = ray.origin, d = ray.dir;
    const float oo = glm::dot(o, o);
    const float *xs = soa_.x.data(), *ys = soa_.y.data(), *zs = soa_.z.data(), *r2 = soa_.r2.data(), *cc = soa_.cc.data();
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

#if RT_SSE
// sphere_candidate() for four rays and one sphere, lane by lane the same
// operations in the same order (so the same decisions): the lanes that may hit.
inline unsigned sphere_candidates4(const glm::vec3& center, float radius, const Rays4& r, __m128 tmax) {
    const __m128 fx = _mm_sub_ps(r.ox, _mm_set1_ps(center.x)), fy = _mm_sub_ps(r.oy, _mm_set1_ps(center.y)),
                 fz = _mm_sub_ps(r.oz, _mm_set1_ps(center.z));
    const __m128 b = _mm_add_ps(_mm_add_ps(_mm_mul_ps(fx, r.dx), _mm_mul_ps(fy, r.dy)), _mm_mul_ps(fz, r.dz));
    const float r2s = radius * radius;
    const __m128 r2 = _mm_set1_ps(r2s);
    const __m128 ff = _mm_add_ps(_mm_add_ps(_mm_mul_ps(fx, fx), _mm_mul_ps(fy, fy)), _mm_mul_ps(fz, fz));
    const __m128 scale = _mm_add_ps(_mm_add_ps(r.oo, _mm_set1_ps(glm::dot(center, center))), r2);
    const __m128 rel = _mm_set1_ps(1e-5f);
    const __m128 margin = _mm_mul_ps(rel, scale);
    const __m128 line = _mm_cmplt_ps(_mm_add_ps(_mm_sub_ps(r2, _mm_sub_ps(ff, _mm_mul_ps(b, b))), margin), _mm_setzero_ps());
    unsigned reject = unsigned(_mm_movemask_ps(line));
    if (reject == 15u) return 0;
    const __m128 c = _mm_sub_ps(ff, r2);
    const __m128 outside = _mm_cmpgt_ps(c, margin);
    if (_mm_movemask_ps(outside) != 0) {
        const __m128 eb = _mm_mul_ps(rel, _mm_sqrt_ps(scale));
        const __m128 reach = _mm_mul_ps(_mm_mul_ps(tmax, _mm_add_ps(_mm_sub_ps(eb, b), _mm_set1_ps(radius))), _mm_set1_ps(1.0001f));
        const __m128 away = _mm_or_ps(_mm_cmpgt_ps(b, eb), _mm_cmpgt_ps(_mm_sub_ps(c, margin), reach));
        reject |= unsigned(_mm_movemask_ps(_mm_and_ps(outside, away)));
    }
    return ~reject & 15u;
}

// The lanes that intersect_sphere_exact() rejects at once, "outside, centre
// behind" (the wall a shadow ray leaves: the one case the float test cannot
// decide), two lanes per SSE2 double operation, each lane the exact test's
// own operations in its order: the same decision.
inline unsigned leaving4(const glm::vec3& center, float radius, const Rays4& r) {
    const __m128d cx = _mm_set1_pd(double(center.x)), cy = _mm_set1_pd(double(center.y)), cz = _mm_set1_pd(double(center.z));
    const __m128d r2 = _mm_set1_pd(double(radius) * radius), zero = _mm_setzero_pd();
    unsigned mask = 0;
    for (int half = 0; half < 2; ++half) {
        auto pick = [half](__m128 v) { return _mm_cvtps_pd(half ? _mm_movehl_ps(v, v) : v); };
        const __m128d fx = _mm_sub_pd(pick(r.ox), cx), fy = _mm_sub_pd(pick(r.oy), cy), fz = _mm_sub_pd(pick(r.oz), cz);
        const __m128d dx = pick(r.dx), dy = pick(r.dy), dz = pick(r.dz);
        // b = -(f . d) <= 0 is f . d >= 0 (NaN: false either way).
        const __m128d fd = _mm_add_pd(_mm_add_pd(_mm_mul_pd(fx, dx), _mm_mul_pd(fy, dy)), _mm_mul_pd(fz, dz));
        const __m128d c = _mm_sub_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(fx, fx), _mm_mul_pd(fy, fy)), _mm_mul_pd(fz, fz)), r2);
        mask |= unsigned(_mm_movemask_pd(_mm_and_pd(_mm_cmpgt_pd(c, zero), _mm_cmpge_pd(fd, zero)))) << (2 * half);
    }
    return mask;
}
#endif

void Aggregate::intersect_direct(const Ray& ray, Hit& hit, RayStats& stats) const {
    RT_COUNT(stats, object_tests, direct_.size() + others_.size());
    for_each_candidate(ray, hit.t, [&](std::size_t i) {
        float t;
        if (intersect_sphere_exact(direct_[i].center, direct_[i].radius, ray, tie_bound(hit.t), t))
            consider(hit, t, direct_[i].object, direct_[i].prim);
        return false;
    });
    intersect_others(ray, hit);
}

void Aggregate::intersect_others(const Ray& ray, Hit& hit) const {
    for (std::uint32_t id : others_) {
        Hit h;
        h.t = tie_bound(hit.t);
        if (objects_[id]->intersect(ray, h)) consider(hit, h, id);
    }
}

bool Aggregate::occluded_others(const Ray& ray, float tmax, RayStats& stats) const {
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
    if (log_) [[unlikely]]
        log_->push_back({ray, hit.t, false});
    const std::uint32_t before = hit.object;
    intersect_direct(ray, hit, stats);
    if (!bvh_.empty()) {
        bvh_.closest(ray, hit.t, [&](std::uint32_t i, float tmax) {
            intersect_leaf(i, ray, tmax, hit);
            return hit.t;
        }, stats);
    }
    return hit.object != before;
}

void Aggregate::intersect_direct4(const Ray* rays, [[maybe_unused]] const Rays4& r, Hit* hits, unsigned active,
                              RayStats& stats) const {
#if RT_SSE
    // Few direct spheres (the huge walls of a mix structure): each tested
    // against the four rays at once. Many (no structure): ray by ray, where
    // the blocked line test over the arrays serves better.
    if (direct_.size() <= 16) {
        RT_COUNT(stats, object_tests, lane_count(active) * (direct_.size() + others_.size()));
        for (std::size_t i = 0; i < direct_.size(); ++i) {
            const __m128 b = _mm_setr_ps(tie_bound(hits[0].t), tie_bound(hits[1].t), tie_bound(hits[2].t), tie_bound(hits[3].t));
            for (unsigned m = sphere_candidates4(direct_[i].center, direct_[i].radius, r, b) & active; m; m &= m - 1) {
                const int k = std::countr_zero(m);
                float t;
                if (intersect_sphere_exact(direct_[i].center, direct_[i].radius, rays[k], tie_bound(hits[k].t), t))
                    consider(hits[k], t, direct_[i].object, direct_[i].prim);
            }
        }
        for (unsigned m = active; m; m &= m - 1) intersect_others(rays[std::countr_zero(m)], hits[std::countr_zero(m)]);
        return;
    }
#endif
    for (unsigned m = active; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        intersect_direct(rays[k], hits[k], stats);
    }
}

unsigned Aggregate::occluded_direct4(const Ray* rays, [[maybe_unused]] const Rays4& r, const float* tmax, unsigned active,
                                 RayStats& stats) const {
    unsigned blocked = 0;
#if RT_SSE
    if (direct_.size() <= 16) {
        const __m128 bound = _mm_setr_ps(tmax[0], tmax[1], tmax[2], tmax[3]);
        std::size_t tested[4] = {direct_.size(), direct_.size(), direct_.size(), direct_.size()};
        for (std::size_t i = 0; i < direct_.size() && (active & ~blocked); ++i) {
            unsigned m = sphere_candidates4(direct_[i].center, direct_[i].radius, r, bound) & active & ~blocked;
            if (m) m &= ~leaving4(direct_[i].center, direct_[i].radius, r);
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
#endif
    for (unsigned m = active; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        if (occluded_direct(rays[k], tmax[k], stats)) blocked |= 1u << k;
    }
    return blocked;
}

unsigned Aggregate::intersect4(const Ray* rays, Hit* hits, unsigned active, RayStats& stats) const {
    // One or two lanes go ray by ray: faster than a packet so empty (at
    // 1 spp one-lane packets took 1.9 times as long; 2 lanes 7 % longer, 3
    // lanes 7 % shorter; original scene, N = 700, Xeon).
    if (lane_count(active) <= 2) {
        unsigned found = 0;
        for (unsigned m = active; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            if (intersect(rays[k], hits[k], stats)) found |= 1u << k;
        }
        return found;
    }
    std::uint32_t before[4];
    float tmax[4];
    for (int k = 0; k < 4; ++k) {
        before[k] = hits[k].object;
        if ((active >> k) & 1u && log_) [[unlikely]]
            log_->push_back({rays[k], hits[k].t, false});
    }
    const Rays4 r(rays, active);
    intersect_direct4(rays, r, hits, active, stats);
    for (int k = 0; k < 4; ++k) tmax[k] = hits[k].t;
    bvh_.traverse4<false>(rays, r, tmax, active, [&](std::uint32_t i, unsigned lanes) {
        const PackedSphere& p = tree_[i];
        unsigned closer = 0;
#if RT_SSE
        // A sphere's float test for the four lanes at once; the exact test
        // for the lanes it keeps.
        if (p.radius >= 0.0f) {
            const __m128 b = _mm_setr_ps(tie_bound(tmax[0]), tie_bound(tmax[1]), tie_bound(tmax[2]), tie_bound(tmax[3]));
            for (unsigned m = lanes & sphere_candidates4(p.center, p.radius, r, b); m; m &= m - 1) {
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
#endif
        for (; lanes; lanes &= lanes - 1) {
            const int k = std::countr_zero(lanes);
            intersect_leaf(i, rays[k], tmax[k], hits[k]);
            if (hits[k].t < tmax[k]) {
                closer |= 1u << k;
                tmax[k] = hits[k].t;
            }
        }
        return closer;
    }, stats);
    unsigned found = 0;
    for (int k = 0; k < 4; ++k)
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
    if (log_) [[unlikely]]
        log_->push_back({ray, tmax, true});
    if (occluded_direct(ray, tmax, stats)) return true;
    return bvh_.any(ray, tmax, [&](std::uint32_t i) { return occluded_leaf(i, ray, tmax); }, stats);
}

unsigned Aggregate::occluded4(const Ray* rays, const float* tmax, unsigned active, RayStats& stats) const {
    if (lane_count(active) <= 2) {  // as intersect4
        unsigned blocked = 0;
        for (unsigned m = active; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            if (occluded(rays[k], tmax[k], stats)) blocked |= 1u << k;
        }
        return blocked;
    }
    float bound[4];
    for (int k = 0; k < 4; ++k) {
        bound[k] = tmax[k];
        if ((active >> k) & 1u && log_) [[unlikely]]
            log_->push_back({rays[k], tmax[k], true});
    }
    const Rays4 r(rays, active);
    const unsigned blocked = occluded_direct4(rays, r, tmax, active, stats);
    // The bound is the shadow ray's length: any-hit never lowers it.
#if RT_SSE
    const __m128 b = _mm_setr_ps(bound[0], bound[1], bound[2], bound[3]);
#endif
    return blocked | bvh_.traverse4<true>(rays, r, bound, active & ~blocked, [&](std::uint32_t i, unsigned lanes) {
        const PackedSphere& p = tree_[i];
        unsigned hit = 0;
#if RT_SSE
        if (p.radius >= 0.0f) {  // the float test for the four lanes at once, the exact one for those it keeps
            for (unsigned m = lanes & sphere_candidates4(p.center, p.radius, r, b); m; m &= m - 1) {
                const int k = std::countr_zero(m);
                float t;
                if (intersect_sphere_exact(p.center, p.radius, rays[k], bound[k], t)) hit |= 1u << k;
            }
            return hit;
        }
#endif
        for (; lanes; lanes &= lanes - 1) {
            const int k = std::countr_zero(lanes);
            if (occluded_leaf(i, rays[k], bound[k])) hit |= 1u << k;
        }
        return hit;
    }, stats);
}

}  // namespace rt
