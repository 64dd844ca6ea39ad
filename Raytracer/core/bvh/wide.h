#pragma once
// A wide BVH for single rays: the binary tree (bvh/bvh.h) collapsed so each
// node holds up to W children, their boxes side by side by component, and a
// ray tests all of them in one pass of Float<W> (Embree's BVH4 and BVH8,
// tinybvh's BVH4/8 layouts; the collapse as in Wald et al., "Getting Rid
// of Packets", 2008: open the child of largest area until W are there).
// W = packet_width: 4 lanes of SSE, 8 of AVX. The boxes are the binary
// tree's, tested by the same slab test (math/aabb.h) widened the same way,
// so what a ray visits can only change in order, never in what it finds:
// the leaf calls see the same primitives, and ties go by index.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <iterator>
#include <vector>

#include "base/check.h"
#include "base/stats.h"
#include "bvh/bvh.h"
#include "math/aabb.h"
#include "math/ray.h"
#include "math/simd.h"

namespace rt {

template <int W>
struct WideNode {
    float lo[3][W], hi[3][W];  // the children's padded boxes, by axis
    std::uint32_t index[W];    // interior child: its node; leaf child: its first entry of Bvh::prims
    std::uint32_t count[W];    // 0 for an interior child, else the primitives in the leaf
    std::uint32_t children;    // slots used, 1 to W; the others are never read
};

template <int W>
class WideBvh {
public:
    WideBvh() = default;
    explicit WideBvh(const Bvh& bvh) {
        if (bvh.empty()) return;
        nodes_.reserve(bvh.nodes().size() / (W - 1) + 1);
        collapse(bvh, 0);
    }
    bool empty() const { return nodes_.empty(); }
    std::size_t size() const { return nodes_.size(); }
    std::size_t memory_bytes() const { return nodes_.size() * sizeof(WideNode<W>); }

    // As Bvh::traverse: leaf(i, tmax) tests primitive prims()[i], lowers
    // tmax to a closer hit and returns true when it found one; AnyHit stops
    // at the first. Returns whether any leaf call hit.
    template <bool AnyHit, class Leaf>
    bool traverse(const Ray& ray, float& tmax, Leaf&& leaf, RayStats& stats) const {
        if (nodes_.empty()) return false;
        const Vec3<W> o(ray.origin), inv(glm::vec3(1.0f) / ray.dir);
        const Float<W> widen = box_widen;
        struct Entry {
            std::uint32_t index, count;  // a node (count 0) or a leaf's entries
            float t;                     // its box's entry distance
        };
        // Each visit pops one entry and pushes at most W, on a path at most
        // Bvh::max_depth nodes long.
        Entry stack[Bvh::max_depth * (W - 1) + 1];
        int sp = 0;
        stack[sp++] = {0, 0, 0.0f};
        bool found = false;
        while (sp > 0) {
            const Entry e = stack[--sp];
            if (!(e.t <= tmax * box_widen)) continue;  // starts beyond the closest hit so far
            if (e.count != 0) {
                RT_COUNT(stats, object_tests, AnyHit ? 0 : e.count);
                for (std::uint32_t i = e.index; i < e.index + e.count; ++i) {
                    if constexpr (AnyHit) {
                        RT_COUNT(stats, object_tests, 1);  // up to the blocker
                        if (leaf(i, tmax)) return true;
                    } else {
                        found |= leaf(i, tmax);
                    }
                }
                continue;
            }
            const WideNode<W>& n = nodes_[e.index];
            RT_COUNT(stats, box_tests, n.children);
            Float<W> t;
            const Vec3<W> lo(Float<W>::load(n.lo[0]), Float<W>::load(n.lo[1]), Float<W>::load(n.lo[2]));
            const Vec3<W> hi(Float<W>::load(n.hi[0]), Float<W>::load(n.hi[1]), Float<W>::load(n.hi[2]));
            unsigned hit = slab_test<W>(lo, hi, o, inv, Float<W>(tmax) * widen, widen, t).bits();
            hit &= (1u << n.children) - 1u;
            if (hit == 0) continue;
            alignas(32) float ts[W];
            t.store(ts);
            // Push the hit children farthest first, so the nearest is popped
            // next: insertion into the stack's top, by entry distance.
            const int base = sp;
            for (; hit; hit &= hit - 1) {
                const int k = std::countr_zero(hit);
                const Entry c{n.index[k], n.count[k], ts[k]};
                int j = sp++;
                while (j > base && stack[j - 1].t < c.t) {
                    stack[j] = stack[j - 1];
                    --j;
                }
                stack[j] = c;
            }
            RT_DCHECK(sp <= int(std::size(stack)));
        }
        return found;
    }

private:
    // Appends the wide node for binary interior node b; returns its index.
    std::uint32_t collapse(const Bvh& bvh, std::uint32_t b) {
        const std::vector<BvhNode>& bn = bvh.nodes();
        std::uint32_t slot[W];
        int used = 0;
        if (bn[b].leaf()) {
            slot[used++] = b;  // a tree that is one leaf
        } else {
            slot[used++] = bn[b].index;
            slot[used++] = bn[b].index + 1;
        }
        // Open the interior child of largest area while there is room.
        while (used < W) {
            int best = -1;
            float best_area = -1.0f;
            for (int k = 0; k < used; ++k)
                if (!bn[slot[k]].leaf() && bn[slot[k]].box.area() > best_area) {
                    best = k;
                    best_area = bn[slot[k]].box.area();
                }
            if (best < 0) break;
            const std::uint32_t open = slot[best];
            slot[best] = bn[open].index;
            slot[used++] = bn[open].index + 1;
        }
        const std::uint32_t at = std::uint32_t(nodes_.size());
        nodes_.emplace_back();
        nodes_[at].children = std::uint32_t(used);
        for (int k = 0; k < W; ++k) {
            const Aabb& box = bn[slot[std::min(k, used - 1)]].box;
            for (int a = 0; a < 3; ++a) {
                nodes_[at].lo[a][k] = box.lo[a];
                nodes_[at].hi[a][k] = box.hi[a];
            }
            nodes_[at].index[k] = 0;
            nodes_[at].count[k] = 0;
        }
        for (int k = 0; k < used; ++k) {
            const BvhNode& c = bn[slot[k]];
            if (c.leaf()) {
                nodes_[at].index[k] = c.index;
                nodes_[at].count[k] = c.count;
            } else {
                const std::uint32_t child = collapse(bvh, slot[k]);  // may reallocate nodes_
                nodes_[at].index[k] = child;
            }
        }
        return at;
    }

    std::vector<WideNode<W>> nodes_;
};

}  // namespace rt
