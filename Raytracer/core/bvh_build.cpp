#include "bvh.h"

#include "check.h"

#include <algorithm>
#include <numeric>

namespace rt {

namespace {

struct Task {
    std::uint32_t node, begin, end;
    int depth;
};

struct Bin {
    Aabb box;
    std::uint32_t count = 0;
};

// Bin of centroid coordinate c in [lo, lo + bins / scale]: in [0, bins - 1]
// for every finite c in that range (the product may round up to bins).
inline int bin_of(float c, double lo, double scale, int bins) {
    return std::min(bins - 1, int((double(c) - lo) * scale));
}

}  // namespace

Bvh::Bvh(std::span<const Aabb> boxes, const BvhConfig& config, const ProgressFn& progress) {
    const auto n = std::uint32_t(boxes.size());
    if (n == 0) return;
    RT_CHECK(config.max_leaf >= 1 && config.bins >= 2 && config.median_below >= 1 && config.median_below <= 32);
    RT_CHECK(boxes.size() < (std::size_t(1) << 31));
    prims_.resize(n);
    std::iota(prims_.begin(), prims_.end(), 0u);
    std::vector<glm::vec3> centroid(n);
    for (std::uint32_t i = 0; i < n; ++i) centroid[i] = boxes[i].centroid();

    nodes_.reserve(2 * std::size_t(n));
    nodes_.push_back({});
    std::vector<Task> work{{0, 0, n, 1}};
    std::vector<Bin> bins(3 * std::size_t(config.bins));  // per axis
    std::vector<double> right_area(std::size_t(config.bins));
    std::vector<std::uint32_t> right_count(std::size_t(config.bins));

    std::uint64_t placed = 0, reported = 0;  // primitives in finished leaves
    int max_task_depth = 0;
    constexpr std::uint64_t report_every = 1 << 16;
    while (!work.empty()) {
        const Task task = work.back();
        work.pop_back();
        max_task_depth = std::max(max_task_depth, task.depth);
        const std::uint32_t count = task.end - task.begin;
        // Large nodes report too: the first splits of a 10^8-object build take
        // seconds each before any leaf is placed (and a signal waits for a report).
        if (progress && count >= report_every) progress("building the BVH", double(placed) / double(n));
        Aabb box, cbox;
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
            box.expand(boxes[prims_[i]]);
            cbox.expand(centroid[prims_[i]]);
        }
        BvhNode& node = nodes_[task.node];
        node.box = box.padded();
        node.index = task.begin;
        node.count = count;

        std::uint32_t mid = 0;  // split point in prims_; 0 = make a leaf
        const bool median = config.builder == BvhBuilder::Median || task.depth > config.median_below;
        if (median ? count <= std::uint32_t(config.max_leaf) : count == 1) {
            mid = 0;
        } else if (median) {
            const int axis = box.longest_axis();
            mid = task.begin + count / 2;
            std::nth_element(prims_.begin() + task.begin, prims_.begin() + mid, prims_.begin() + task.end,
                             [&](std::uint32_t a, std::uint32_t b) { return centroid[a][axis] < centroid[b][axis]; });
        } else {
            // Binned SAH over all three axes of the centroid bounds. Bin indices
            // and costs are computed in double: for centroids near the float
            // limit the float extent overflows, and for spans below ~5e-38 the
            // float scale bins / extent does; either made the index NaN.
            double best_cost = INFINITY;
            int best_axis = -1, best_split = 0;
            double best_lo = 0.0, best_scale = 0.0;
            // One pass over the node's primitives bins them along all three axes
            // (each box read once, not once per axis).
            double lo[3], scale[3];
            bool usable[3];
            for (int axis = 0; axis < 3; ++axis) {
                lo[axis] = cbox.lo[axis];
                const double extent = double(cbox.hi[axis]) - lo[axis];
                usable[axis] = extent > 0.0;
                scale[axis] = usable[axis] ? double(config.bins) / extent : 0.0;
            }
            for (Bin& b : bins) b = {};
            const std::size_t nb = std::size_t(config.bins);
            for (std::uint32_t i = task.begin; i < task.end; ++i) {
                const std::uint32_t p = prims_[i];
                const Aabb& pb = boxes[p];
                const glm::vec3& c = centroid[p];
                for (int axis = 0; axis < 3; ++axis) {
                    if (!usable[axis]) continue;
                    Bin& b = bins[std::size_t(axis) * nb + std::size_t(bin_of(c[axis], lo[axis], scale[axis], config.bins))];
                    b.box.expand(pb);
                    ++b.count;
                }
            }
            for (int axis = 0; axis < 3; ++axis) {
                if (!usable[axis]) continue;
                const Bin* ab = &bins[std::size_t(axis) * nb];
                Aabb acc;
                std::uint32_t acc_count = 0;
                for (int k = config.bins - 1; k > 0; --k) {
                    acc.expand(ab[k].box);
                    acc_count += ab[k].count;
                    right_area[std::size_t(k)] = acc_count ? acc.area_double() : 0.0;
                    right_count[std::size_t(k)] = acc_count;
                }
                acc = {};
                acc_count = 0;
                for (int k = 0; k < config.bins - 1; ++k) {
                    acc.expand(ab[k].box);
                    acc_count += ab[k].count;
                    const std::uint32_t rc = right_count[std::size_t(k) + 1];
                    if (acc_count == 0 || rc == 0) continue;
                    const double cost = acc.area_double() * double(acc_count) + right_area[std::size_t(k) + 1] * double(rc);
                    if (cost < best_cost) {
                        best_cost = cost;
                        best_axis = axis;
                        best_split = k + 1;
                        best_lo = lo[axis];
                        best_scale = scale[axis];
                    }
                }
            }
            const double area = box.area_double();
            const double split_cost = config.traversal_cost + (area > 0.0 ? best_cost / area : INFINITY);
            const bool must_split = count > std::uint32_t(config.max_leaf);
            if (best_axis >= 0 && (must_split || split_cost < double(count))) {
                const auto it = std::partition(prims_.begin() + task.begin, prims_.begin() + task.end, [&](std::uint32_t p) {
                    return bin_of(centroid[p][best_axis], best_lo, best_scale, config.bins) < best_split;
                });
                mid = std::uint32_t(it - prims_.begin());
            } else if (must_split) {
                // All centroids equal (or no plane helps): halve by index.
                mid = task.begin + count / 2;
            }
        }
        if (mid == 0 || mid == task.begin || mid == task.end) {  // leaf
            placed += count;
            if (progress && placed - reported >= report_every) {
                reported = placed;
                progress("building the BVH", double(placed) / double(n));
            }
            continue;
        }
        const auto child = std::uint32_t(nodes_.size());
        nodes_[task.node].index = child;
        nodes_[task.node].count = 0;
        nodes_.push_back({});
        nodes_.push_back({});
        work.push_back({child + 1, mid, task.end, task.depth + 1});
        work.push_back({child, task.begin, mid, task.depth + 1});
    }
    // No shrink_to_fit: the reserve beyond size() was never touched (no resident
    // memory), and the copy would double the nodes at the peak.
    RT_CHECK(max_task_depth <= max_depth);  // what the traversal stack holds (see median_below)
}

}  // namespace rt
