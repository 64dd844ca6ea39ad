#pragma once
// How a BVH is built: the builder's choice and its parameters. The builder
// itself (bvh/build.cpp) works on boxes and centroids only, so one builder
// serves spheres, triangles and whole objects; the nodes and their traversal
// are in bvh/bvh.h.
#include <cstdint>

namespace rt {

enum class BvhBuilder : std::uint8_t {
    Median,  // the original's: split at the median centroid along the node box's longest axis
    Sah,     // binned surface area heuristic
};

struct BvhSettings {
    BvhBuilder builder = BvhBuilder::Sah;  // how nodes are split
    int max_leaf = 4;  // most primitives per leaf (median: leaves hold 1..max_leaf); 4 by measurement
    int bins = 16;  // SAH: centroid bins per axis (a node of n primitives uses min(bins, 4 + n / 20), as Embree does)
    float traversal_cost = 1.0f;  // SAH: cost of visiting a node, relative to one primitive test (one block's)
    int block = 1;  // SAH: primitives a leaf tests at once; a leaf costs its count in blocks (Embree's sahBlockSize)
    int median_below = 32;  // deeper than this, split at the median: depth <= this + log2(n) + 1 <= 64
    int threads = 0;        // build threads (the tree is the same for any count); 0 = all hardware threads
};

}  // namespace rt
