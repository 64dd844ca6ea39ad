#pragma once
// Bounding volume hierarchy over anything with a box: the nodes and their
// traversal (the builders, over boxes and centroids only, are in
// bvh/config.h and bvh/build.cpp). Nodes live in one flat array of 32-byte nodes with
// siblings side by side; one iterative traversal with a fixed stack, nearer
// child first, pruned by the closest hit so far, serves closest hits and,
// stopping at the first hit, shadow rays.
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "base/progress.h"
#include "base/stats.h"
#include "bvh/config.h"
#include "math/aabb.h"
#include "math/ray.h"
#include "math/rays.h"
#include "math/simd.h"

namespace rt {

struct BvhNode {
    Aabb box;             // padded bounds of everything below
    std::uint32_t index;  // interior: first of two adjacent children; leaf: first entry of Bvh::prims
    std::uint32_t count;  // 0 for an interior node, else the number of primitives in the leaf
    bool leaf() const { return count != 0; }
};
static_assert(sizeof(BvhNode) == 32, "two nodes per cache line");

class Bvh {
public:
    // Traversal stack size, and the deepest tree the builder makes: below
    // config.median_below (<= 32) it splits at the median, which halves the
    // count, so depth <= 32 + log2(n) + 1 <= 64 for n < 2^31.
    static constexpr int max_depth = 64;

    Bvh() = default;
    // progress, when given, hears of the build every 65,536 primitives placed
    // in leaves and at every node of 65,536 or more.
    Bvh(std::span<const Aabb> boxes, const BvhSettings& config, const ProgressFn& progress = {});

    bool empty() const { return nodes_.empty(); }
    const std::vector<BvhNode>& nodes() const { return nodes_; }
    // Gives each leaf a new first entry, f(first, count): the owner then
    // keeps the leaf's primitives where it says (as Embree's primitive
    // blocks; TriangleMesh's blocks of 4), and traversal passes that
    // number to its leaf. prims() keeps the build's order.
    template <class F>
    void renumber_leaves(F&& f) {
        for (BvhNode& n : nodes_)
            if (n.leaf()) n.index = f(n.index, n.count);
    }
    // Leaf order: prims()[node.index + i] is the index into the build's boxes.
    const std::vector<std::uint32_t>& prims() const { return prims_; }

    int depth() const;
    // SAH cost: expected node visits plus primitive tests for a ray through
    // the root box, with the config's costs (interior = traversal_cost, test = 1).
    double sah_cost(float traversal_cost = 1.0f) const;
    std::size_t memory_bytes() const { return nodes_.size() * sizeof(BvhNode) + prims_.size() * sizeof(std::uint32_t); }

    // The traversal of closest and any hits (madmann91/bvh's form): leaf(i,
    // tmax) tests primitive prims()[i] against (0, tmax), lowers tmax to a
    // closer hit and returns true when it found one. AnyHit stops at the
    // first such leaf; otherwise the search runs on, pruned by tmax. Returns
    // whether any leaf hit. StackSize entries suffice for a tree of depth
    // StackSize + 1 (one deferred sibling per level); the builder's trees
    // fit the default. (Tests pass small sizes.)
    // A leaf that takes (first, count, tmax, stats) instead tests a whole
    // leaf's entries in one call, and counts its own object tests.
    template <bool AnyHit, int StackSize = max_depth, class Leaf>
    bool traverse(const Ray& ray, float& tmax, Leaf&& leaf, RayStats& stats) const;

    // N rays at once (a packet: coherent rays, such as a pixel's camera
    // samples, share the node visits; N = packet_width, math/simd.h): lane k is rays[k] with its own bound
    // tmax[k], traced when bit k of active is set. leaf(i, lanes) tests
    // primitive prims()[i] for the lanes set in lanes, as traverse()'s leaf
    // does for one ray (lowering tmax[k] to a closer hit), and returns the
    // lanes it hit. A node is visited while any lane may still hit in it.
    // Returns the lanes whose leaf calls found a hit (AnyHit: lanes stop at
    // their first).
    // The answers are lane by lane those of traverse(); only the order of
    // leaves differs, which ties broken by index make invisible.
    // packet: the rays by component (built with active or a superset of it).
    template <bool AnyHit, int N, class Leaf>
    unsigned traverse_packet(const Rays<N>& packet, float* tmax, unsigned active, Leaf&& leaf, RayStats& stats) const;

private:
    std::vector<BvhNode> nodes_;
    std::vector<std::uint32_t> prims_;
};

// Robust slab test (pbrt-v4's Bounds3::IntersectP, after Ize, "Robust BVH Ray
// Traversal"): each slab distance (lo - o) * inv carries a relative error of
// at most gamma(3), so the far distance of every slab, and the search bound,
// are widened by 1 + 2 gamma(3). Without the widened slabs, a ray from 10^7
// units away misses the box of a unit sphere it hits (the slabs' intervals,
// each off by ~0.3 units, no longer overlap); without the widened bound, the
// box of a hit just before the current closest one is pruned. Tests:
// Aggregate.FarRaysMatchBruteForce.
inline constexpr float box_widen = 1.0f + 2.0f * (3.0f * 0x1p-24f) / (1.0f - 3.0f * 0x1p-24f);
inline float box_entry(const Aabb& b, const glm::vec3& o, const glm::vec3& inv, float tmax) {
    return intersect_aabb(b, o, inv, tmax * box_widen, box_widen);
}

// Both children of a node (adjacent in memory) at once: the entry distance of
// each, +inf for a miss. The SSE path computes exactly the slab test of
// intersect_aabb (far slabs widened), both boxes side by side; elsewhere the
// scalar one runs twice.
struct RayBoxes {
    glm::vec3 origin, inv;
#if RT_SSE
    __m128 o, i;
    explicit RayBoxes(const Ray& r)
        : origin(r.origin),
          inv(1.0f / r.dir),
          o(_mm_setr_ps(origin.x, origin.y, origin.z, 0.0f)),
          i(_mm_setr_ps(inv.x, inv.y, inv.z, 0.0f)) {}
#else
    explicit RayBoxes(const Ray& r) : origin(r.origin), inv(1.0f / r.dir) {}
#endif
};

inline void intersect_children(const BvhNode* pair, const RayBoxes& r, float tmax, float& tl, float& tr) {
    tmax *= box_widen;
#if RT_SSE
    // Node layout: lo.xyz at bytes 0..11, hi.xyz at 12..23, the child index
    // at 24..27. Lane 3 of each load is unused, and is cleared before any
    // arithmetic: the hi load's lane 3 is the integer index, a denormal as a
    // float below 2^23, which some CPUs handle in microcode on every node
    // (a bitwise AND is not float arithmetic and takes no such assist).
    const float* l = &pair[0].box.lo.x;
    const float* h = &pair[1].box.lo.x;
    const __m128 xyz = _mm_castsi128_ps(_mm_setr_epi32(-1, -1, -1, 0));
    const __m128 l_lo = _mm_mul_ps(_mm_sub_ps(_mm_and_ps(_mm_loadu_ps(l), xyz), r.o), r.i);
    const __m128 l_hi = _mm_mul_ps(_mm_sub_ps(_mm_and_ps(_mm_loadu_ps(l + 3), xyz), r.o), r.i);
    const __m128 r_lo = _mm_mul_ps(_mm_sub_ps(_mm_and_ps(_mm_loadu_ps(h), xyz), r.o), r.i);
    const __m128 r_hi = _mm_mul_ps(_mm_sub_ps(_mm_and_ps(_mm_loadu_ps(h + 3), xyz), r.o), r.i);
    const __m128 l_near = _mm_min_ps(l_lo, l_hi), l_far = _mm_max_ps(l_lo, l_hi);
    const __m128 r_near = _mm_min_ps(r_lo, r_hi), r_far = _mm_max_ps(r_lo, r_hi);
    // Lanes [x_l, x_r, y_l, y_r] and [z_l, z_r, -, -]: reduce over axes for both boxes.
    const __m128 n01 = _mm_unpacklo_ps(l_near, r_near), n2 = _mm_unpackhi_ps(l_near, r_near);
    const __m128 f01 = _mm_unpacklo_ps(l_far, r_far), f2 = _mm_unpackhi_ps(l_far, r_far);
    const __m128 near = _mm_max_ps(_mm_max_ps(n01, _mm_movehl_ps(n01, n01)), _mm_max_ps(n2, _mm_setzero_ps()));
    // The far slab distances widened once after the reduction: w min(a, b, c)
    // equals min(w a, w b, w c) bit for bit (w > 0, rounding is monotonic).
    const __m128 far_slabs =
        _mm_mul_ps(_mm_min_ps(_mm_min_ps(f01, _mm_movehl_ps(f01, f01)), f2), _mm_set1_ps(box_widen));
    const __m128 far = _mm_min_ps(far_slabs, _mm_set1_ps(tmax));
    const __m128 hit = _mm_cmple_ps(near, far);
    const __m128 t = _mm_or_ps(_mm_and_ps(hit, near), _mm_andnot_ps(hit, _mm_set1_ps(INFINITY)));
    tl = _mm_cvtss_f32(t);
    tr = _mm_cvtss_f32(_mm_shuffle_ps(t, t, 1));
#else
    tl = intersect_aabb(pair[0].box, r.origin, r.inv, tmax, box_widen);
    tr = intersect_aabb(pair[1].box, r.origin, r.inv, tmax, box_widen);
#endif
}

template <bool AnyHit, int StackSize, class Leaf>
bool Bvh::traverse(const Ray& ray, float& tmax, Leaf&& leaf, RayStats& stats) const {
    if (nodes_.empty()) return false;
    const RayBoxes rb(ray);
    struct Entry {
        std::uint32_t node;
        float t;  // entry distance of its box: popped only while it starts before the closest hit
    };
    Entry stack[StackSize];
    int sp = 0;
    bool found = false;
    RT_COUNT(stats, box_tests, 1);
    if (box_entry(nodes_[0].box, rb.origin, rb.inv, tmax) == INFINITY) return false;
    std::uint32_t node = 0;
    for (;;) {
        const BvhNode& n = nodes_[node];
        if (n.leaf()) {
            if constexpr (std::is_invocable_r_v<bool, Leaf&, std::uint32_t, std::uint32_t, float&, RayStats&>) {
                if (leaf(n.index, n.count, tmax, stats)) {
                    if constexpr (AnyHit) return true;
                    found = true;
                }
            } else if constexpr (AnyHit) {
                for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                    RT_COUNT(stats, object_tests, 1);  // up to the blocker
                    if (leaf(i, tmax)) return true;
                }
            } else {
                RT_COUNT(stats, object_tests, n.count);
                for (std::uint32_t i = n.index; i < n.index + n.count; ++i) found |= leaf(i, tmax);
            }
        } else {
            RT_COUNT(stats, box_tests, 2);
            float tl, tr;
            intersect_children(&nodes_[n.index], rb, tmax, tl, tr);
            // Nearer child first: it holds the closest hit, or a blocker, more often.
            std::uint32_t near = n.index, far = n.index + 1;
            if (tr < tl) {
                std::swap(tl, tr);
                std::swap(near, far);
            }
            if (tl != INFINITY) {
                if (tr != INFINITY) {
                    RT_DCHECK(sp < StackSize);
                    stack[sp++] = {far, tr};
                }
                node = near;
                continue;
            }
        }
        // Pop the next node that still starts before the closest hit.
        for (;;) {
            if (sp == 0) return found;
            const Entry e = stack[--sp];
            if (e.t <= tmax * box_widen) {
                node = e.node;
                break;
            }
        }
    }
}

template <bool AnyHit, int N, class Leaf>
unsigned Bvh::traverse_packet(const Rays<N>& packet, float* tmax, unsigned active, Leaf&& leaf, RayStats& stats) const {
    unsigned found = 0;
    if (nodes_.empty() || active == 0) return 0;
    const Float<N> one = 1.0f;
    const Vec3<N> o = packet.o;  // a copy: the leaf calls may write memory, which a reference would make it reload
    const Vec3<N> inv(one / packet.d.x, one / packet.d.y, one / packet.d.z);
    const Float<N> widen = box_widen;
    Float<N> bound;  // tmax * box_widen per lane, for the box tests (0 for unused lanes)
    auto load_bound = [&] {
        bound = Float<N>::from([&](int k) { return (active >> k) & 1u ? tmax[k] : 0.0f; }) * widen;
    };
    load_bound();
    // The slab test of intersect_aabb for the N rays and one box: the
    // lanes that hit, their entry distances in t.
    auto box = [&](const Aabb& b, Float<N>& t) { return slab_test<N>(b, o, inv, bound, widen, t).bits(); };
    struct Entry {
        Float<N> t;  // entry distance of its box, per lane
        std::uint32_t node;
        unsigned lanes;  // the lanes that hit its box
    };
    Entry stack[max_depth];
    int sp = 0;
    Float<N> t_root;
    RT_COUNT(stats, box_tests, lane_count(active));
    unsigned lanes = box(nodes_[0].box, t_root) & active;
    std::uint32_t node = 0;
    while (lanes) {
        const BvhNode& n = nodes_[node];
        if (n.leaf()) {
            // Each primitive for all the lanes at once (a leaf may test
            // them side by side); a lane's primitives in index order, as in
            // traverse().
            for (std::uint32_t i = n.index; i < n.index + n.count && lanes; ++i) {
                RT_COUNT(stats, object_tests, lane_count(lanes));  // any hit: up to each lane's blocker
                const unsigned hit = leaf(i, lanes);
                found |= hit;
                if constexpr (AnyHit) {
                    active &= ~hit;
                    lanes &= ~hit;
                }
            }
            if constexpr (AnyHit) {
                if (active == 0) return found;
            } else {
                load_bound();  // closer hits lowered some lanes' bounds (any-hit bounds never change)
            }
        } else {
            RT_COUNT(stats, box_tests, 2 * lane_count(lanes));
            Float<N> tl, tr;
            const unsigned ml = box(nodes_[n.index].box, tl) & lanes, mr = box(nodes_[n.index + 1].box, tr) & lanes;
            if (ml && mr) {
                // Nearer child first, as the first lane that hits both sees
                // it (or, when no lane hits both, the first lane that hits one).
                const unsigned both = ml & mr;
                const int k = std::countr_zero(both ? both : ml | mr);
                const bool right_first = tr.lane(k) < tl.lane(k);
                RT_DCHECK(sp < max_depth);
                stack[sp++] = right_first ? Entry{tl, n.index, ml} : Entry{tr, n.index + 1, mr};
                node = right_first ? n.index + 1 : n.index;
                lanes = right_first ? mr : ml;
                continue;
            }
            if (ml | mr) {
                node = ml ? n.index : n.index + 1;
                lanes = ml | mr;
                continue;
            }
        }
        // Pop the next node that some lane still reaches before its closest hit.
        lanes = 0;
        while (sp > 0 && lanes == 0) {
            const Entry& e = stack[--sp];
            lanes = e.lanes & active & (e.t <= bound).bits();
            node = e.node;
        }
    }
    return found;
}

}  // namespace rt
