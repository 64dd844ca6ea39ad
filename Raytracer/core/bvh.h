#pragma once
// Bounding volume hierarchy over anything with a box: built from boxes and
// centroids only, so one builder serves spheres, triangles and whole objects.
// Nodes live in one flat array of 32-byte nodes with siblings side by side;
// traversal is iterative with a fixed stack, nearer child first, pruned by the
// closest hit so far, and stops at the first hit for shadow rays.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "aabb.h"
#include "ray.h"
#include "stats.h"

namespace rt {

enum class BvhBuilder : std::uint8_t {
    Median,  // the original's: split at the median centroid along the node box's longest axis
    Sah,     // binned surface area heuristic
};

struct BvhConfig {
    BvhBuilder builder = BvhBuilder::Sah;  // how nodes are split
    int max_leaf = 2;                      // most primitives per leaf (median: leaves hold 1..max_leaf)
    int bins = 16;                         // SAH: centroid bins per axis
    float traversal_cost = 1.0f;           // SAH: cost of visiting a node, relative to one primitive test
    int median_below = 32;                 // deeper than this, split at the median: depth <= this + log2(n) + 1 <= 64
};

struct BvhNode {
    Aabb box;              // padded bounds of everything below
    std::uint32_t index;   // interior: first of two adjacent children; leaf: first entry of Bvh::prims
    std::uint32_t count;   // 0 for an interior node, else the number of primitives in the leaf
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
    Bvh(std::span<const Aabb> boxes, const BvhConfig& config);

    bool empty() const { return nodes_.empty(); }
    const std::vector<BvhNode>& nodes() const { return nodes_; }
    // Leaf order: prims()[node.index + i] is the index into the build's boxes.
    const std::vector<std::uint32_t>& prims() const { return prims_; }

    int depth() const;
    // SAH cost: expected node visits plus primitive tests for a ray through
    // the root box, with the config's costs (interior = traversal_cost, test = 1).
    double sah_cost(float traversal_cost = 1.0f) const;
    std::size_t memory_bytes() const { return nodes_.size() * sizeof(BvhNode) + prims_.size() * sizeof(std::uint32_t); }

    // Closest hit. leaf(i, tmax) tests primitive prims()[i]; it returns the
    // new closest distance (or tmax when nothing closer). tmax is the search
    // bound and shrinks as hits are found.
    template <class Leaf>
    float closest(const Ray& ray, float tmax, Leaf&& leaf, RayStats& stats) const;

    // Any hit: leaf(i) returns true when primitive prims()[i] blocks the ray
    // before tmax; traversal stops there.
    template <class Leaf>
    bool any(const Ray& ray, float tmax, Leaf&& leaf, RayStats& stats) const;

private:
    std::vector<BvhNode> nodes_;
    std::vector<std::uint32_t> prims_;
};

// Box tests widen the search bound by 1 + 2 gamma(3) (as pbrt's robust slab
// test does), so float rounding never drops a box that the ray enters before tmax.
inline constexpr float box_widen = 1.0f + 2.0f * (3.0f * 0x1p-24f) / (1.0f - 3.0f * 0x1p-24f);
inline float box_entry(const Aabb& b, const glm::vec3& o, const glm::vec3& inv, float tmax) {
    return intersect_aabb(b, o, inv, tmax * box_widen);
}

template <class Leaf>
float Bvh::closest(const Ray& ray, float tmax, Leaf&& leaf, RayStats& stats) const {
    if (nodes_.empty()) return tmax;
    const glm::vec3 inv = 1.0f / ray.dir;
    struct Entry {
        std::uint32_t node;
        float t;
    };
    Entry stack[max_depth];
    int sp = 0;
    RT_COUNT(stats, box_tests, 1);
    float t_root = box_entry(nodes_[0].box, ray.origin, inv, tmax);
    if (t_root == INFINITY) return tmax;
    std::uint32_t node = 0;
    for (;;) {
        const BvhNode& n = nodes_[node];
        if (n.leaf()) {
            RT_COUNT(stats, object_tests, n.count);
            for (std::uint32_t i = n.index; i < n.index + n.count; ++i) tmax = leaf(i, tmax);
        } else {
            RT_COUNT(stats, box_tests, 2);
            float tl = box_entry(nodes_[n.index].box, ray.origin, inv, tmax);
            float tr = box_entry(nodes_[n.index + 1].box, ray.origin, inv, tmax);
            std::uint32_t near = n.index, far = n.index + 1;
            if (tr < tl) {
                std::swap(tl, tr);
                std::swap(near, far);
            }
            if (tl != INFINITY) {
                if (tr != INFINITY) stack[sp++] = {far, tr};
                node = near;
                continue;
            }
        }
        // Pop the next node that still starts before the closest hit.
        for (;;) {
            if (sp == 0) return tmax;
            const Entry e = stack[--sp];
            if (e.t <= tmax * box_widen) {
                node = e.node;
                break;
            }
        }
    }
}

template <class Leaf>
bool Bvh::any(const Ray& ray, float tmax, Leaf&& leaf, RayStats& stats) const {
    if (nodes_.empty()) return false;
    const glm::vec3 inv = 1.0f / ray.dir;
    std::uint32_t stack[max_depth];
    int sp = 0;
    RT_COUNT(stats, box_tests, 1);
    if (box_entry(nodes_[0].box, ray.origin, inv, tmax) == INFINITY) return false;
    std::uint32_t node = 0;
    for (;;) {
        const BvhNode& n = nodes_[node];
        if (n.leaf()) {
            for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                RT_COUNT(stats, object_tests, 1);
                if (leaf(i)) return true;
            }
        } else {
            RT_COUNT(stats, box_tests, 2);
            const float tl = box_entry(nodes_[n.index].box, ray.origin, inv, tmax);
            const float tr = box_entry(nodes_[n.index + 1].box, ray.origin, inv, tmax);
            if (tl != INFINITY || tr != INFINITY) {
                // Nearer first: a blocker is likelier close to the surface.
                const bool left_first = tl <= tr;
                const std::uint32_t first = left_first ? n.index : n.index + 1;
                if (tl != INFINITY && tr != INFINITY) stack[sp++] = left_first ? n.index + 1 : n.index;
                node = first;
                continue;
            }
        }
        if (sp == 0) return false;
        node = stack[--sp];
    }
}

}  // namespace rt
