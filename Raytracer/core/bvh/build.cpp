#include "bvh/bvh.h"

#include "base/check.h"
#include "base/parallel.h"
#include "math/simd.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <utility>

namespace rt {

namespace {

// A primitive as the builder moves it: its box's centroid and its index,
// 16 bytes, partitioned in place so every pass over a node reads its
// centroids in order (the boxes, read once per node, by index).
struct Ref {
    glm::vec3 c;
    std::uint32_t prim;
};
static_assert(sizeof(Ref) == 16, "one vector load");

struct Task {
    std::uint32_t node, begin, end;
    int depth;
    Aabb box, cbox;  // of the primitives' boxes, and of their centroids
};

// One box or point per vector (math/simd.h's Float<4>): lanes x, y, z and
// one unused, which the loads fill with whatever follows the three floats.
using V4 = Float<4>;
inline V4 set(float x, float y, float z) {
    return V4::from([&](int k) { return k == 0 ? x : k == 1 ? y : k == 2 ? z : 0.0f; });
}
// The box's lo and hi: lanes 0 to 2 of two loads within its 24 bytes.
inline V4 load_lo(const Aabb& b) { return V4::load(&b.lo.x); }
inline V4 load_hi(const Aabb& b) { return shuffle<1, 2, 3, 0>(V4::load(&b.lo.z)); }  // from lo.z, hi.x, hi.y, hi.z
// Bins of a centroid along x, y and z: min(top, int((c - lo) * scale)).
// Lane 3 of the load is the index's bits, cleared before any arithmetic
// (as a float a denormal, which some CPUs handle in microcode).
inline void bins_of(const Ref& r, V4 lo, V4 scale, V4 top, int out[4]) {
    const V4 c = select(Mask<4>::from([](int k) { return k < 3; }), V4::load(&r.c.x), V4(0.0f));
    truncate(min((c - lo) * scale, top), out);
}
inline V4 pick(bool first, V4 a, V4 b) {
    return select(Mask<4>::from([&](int) { return first; }), a, b);
}

struct Box4 {
    V4 lo = set(INFINITY, INFINITY, INFINITY), hi = set(-INFINITY, -INFINITY, -INFINITY);
    void expand(V4 l, V4 h) {
        lo = min(lo, l);
        hi = max(hi, h);
    }
    void expand(const Box4& b) { expand(b.lo, b.hi); }
    // expand(p, p) when grow, else nothing, without a branch.
    void expand_if(bool grow, V4 p) {
        expand(pick(grow, p, set(INFINITY, INFINITY, INFINITY)), pick(grow, p, set(-INFINITY, -INFINITY, -INFINITY)));
    }
    Aabb aabb() const { return {{lo.lane(0), lo.lane(1), lo.lane(2)}, {hi.lane(0), hi.lane(1), hi.lane(2)}}; }
};

// Bin of centroid coordinate c in [lo, lo + bins / scale], in double: in
// [0, bins - 1] for every finite c in that range (the product may round up
// to bins). For nodes whose float extent overflows, or whose float scale
// bins / extent does (spans below ~5e-38), where the float bins would be NaN.
inline int bin_of(float c, double lo, double scale, int bins) {
    return std::min(bins - 1, int((double(c) - lo) * scale));
}

// Bounds of the boxes and of the centroids of refs [begin, end).
void bounds_of(const std::vector<Ref>& refs, std::span<const Aabb> boxes, std::uint32_t begin, std::uint32_t end,
               Aabb& box, Aabb& cbox) {
    Box4 b, c;
    for (std::uint32_t i = begin; i < end; ++i) {
        const Aabb& pb = boxes[refs[i].prim];
        b.expand(load_lo(pb), load_hi(pb));
        const V4 ci = V4::load(&refs[i].c.x);
        c.expand(ci, ci);
    }
    box = b.aabb();
    cbox = c.aabb();
}

// Below this many primitives a build stays on one thread (starting threads
// costs more than it saves).
constexpr std::uint32_t parallel_from = 1u << 14;

// One node's split, with its scratch bins: one per build thread.
class Splitter {
public:
    Splitter(std::span<const Aabb> boxes, const BvhSettings& config, std::vector<Ref>& refs)
        : boxes(boxes),
          config(config),
          refs(refs),
          nb(std::size_t(config.bins)),
          bins(3 * nb),
          bin_count(3 * nb),
          right_area(nb),
          right_count(nb) {}

    // A leaf's test cost in blocks of config.block primitives (the SAH's unit).
    double blocks(std::uint32_t n) const {
        const auto b = std::uint32_t(config.block);
        const std::uint32_t whole = (n + b - 1) / b;  // rounded up: a block is tested whole
        return double(whole);
    }

    // Fills node from task; returns false for a leaf, else left's and
    // right's ranges, depths and bounds (their node numbers are the caller's).
    bool split(const Task& task, BvhNode& node, Task& left, Task& right) {
        const std::uint32_t count = task.end - task.begin;
        const Aabb& box = task.box;
        const Aabb& cbox = task.cbox;
        node.box = box.padded();
        node.index = task.begin;
        node.count = count;

        std::uint32_t mid = 0;  // split point in refs; 0 = make a leaf
        left = {0, task.begin, 0, task.depth + 1, {}, {}};
        right = {0, 0, task.end, task.depth + 1, {}, {}};
        bool bounded = false;  // left's and right's boxes computed on the way
        const bool median = config.builder == BvhBuilder::Median || task.depth > config.median_below;
        if (median ? count <= std::uint32_t(config.max_leaf) : count == 1) {
            mid = 0;
        } else if (median) {
            const int axis = box.longest_axis();
            mid = task.begin + count / 2;
            std::nth_element(refs.begin() + task.begin, refs.begin() + mid, refs.begin() + task.end,
                             [&](const Ref& a, const Ref& b) { return a.c[axis] < b.c[axis]; });
        } else {
            // Binned SAH over all three axes of the centroid bounds, in one
            // pass over the node's primitives (each box read once, binned
            // along every axis). Bins in float where the float extent and
            // scale are finite, else in double (see bin_of).
            const int nbins = std::min(config.bins, 4 + int(count / 20));
            float lo[3], scale[3];
            double lo_d[3], scale_d[3];
            bool usable[3], exact = false;
            for (int axis = 0; axis < 3; ++axis) {
                lo[axis] = cbox.lo[axis];
                lo_d[axis] = lo[axis];
                const double extent = double(cbox.hi[axis]) - lo_d[axis];
                usable[axis] = extent > 0.0;
                scale_d[axis] = usable[axis] ? double(nbins) / extent : 0.0;
                const float extent_f = cbox.hi[axis] - cbox.lo[axis];
                scale[axis] = usable[axis] ? float(nbins) / extent_f : 0.0f;
                if (usable[axis] && !(std::isfinite(extent_f) && std::isfinite(scale[axis]))) exact = true;
            }
            const V4 lo4 = set(lo[0], lo[1], lo[2]), scale4 = set(scale[0], scale[1], scale[2]);
            const V4 top = set(float(nbins - 1), float(nbins - 1), float(nbins - 1));
            auto bin = [&](const Ref& r, int out[4]) {
                if (!exact) return bins_of(r, lo4, scale4, top, out);
                for (int a = 0; a < 3; ++a) out[a] = usable[a] ? bin_of(r.c[a], lo_d[a], scale_d[a], nbins) : 0;
            };
            for (int axis = 0; axis < 3; ++axis) {
                std::fill_n(bins.begin() + std::ptrdiff_t(std::size_t(axis) * nb), nbins, Box4{});
                std::fill_n(bin_count.begin() + std::ptrdiff_t(std::size_t(axis) * nb), nbins, 0u);
            }
            for (std::uint32_t i = task.begin; i < task.end; ++i) {
                alignas(16) int k[4];
                bin(refs[i], k);
                const Aabb& pb = boxes[refs[i].prim];
                const V4 l = load_lo(pb), h = load_hi(pb);
                for (int axis = 0; axis < 3; ++axis) {
                    const std::size_t at = std::size_t(axis) * nb + std::size_t(k[axis]);
                    bins[at].expand(l, h);
                    ++bin_count[at];
                }
            }
            double best_cost = INFINITY;
            int best_axis = -1, best_split = 0;
            for (int axis = 0; axis < 3; ++axis) {
                if (!usable[axis]) continue;
                const Box4* ab = &bins[std::size_t(axis) * nb];
                const std::uint32_t* ac = &bin_count[std::size_t(axis) * nb];
                Box4 acc;
                std::uint32_t acc_count = 0;
                // An empty bin changes neither side: its split costs what the
                // one before it does (so the first of them wins), and its
                // areas are its neighbour's. Small nodes leave most bins empty.
                double area_acc = 0.0;
                for (int k = nbins - 1; k > 0; --k) {
                    if (ac[k] != 0) {
                        acc.expand(ab[k]);
                        acc_count += ac[k];
                        area_acc = acc.aabb().area_double();
                    }
                    right_area[std::size_t(k)] = area_acc;
                    right_count[std::size_t(k)] = acc_count;
                }
                acc = {};
                acc_count = 0;
                for (int k = 0; k < nbins - 1; ++k) {
                    if (ac[k] == 0) continue;
                    acc.expand(ab[k]);
                    acc_count += ac[k];
                    const std::uint32_t rc = right_count[std::size_t(k) + 1];
                    if (acc_count == 0 || rc == 0) continue;
                    const double cost =
                        acc.aabb().area_double() * blocks(acc_count) + right_area[std::size_t(k) + 1] * blocks(rc);
                    if (cost < best_cost) {
                        best_cost = cost;
                        best_axis = axis;
                        best_split = k + 1;
                    }
                }
            }
            const double area = box.area_double();
            const double split_cost = config.traversal_cost + (area > 0.0 ? best_cost / area : INFINITY);
            const bool must_split = count > std::uint32_t(config.max_leaf);
            if (best_axis >= 0 && (must_split || split_cost < blocks(count))) {
                // Partition by the chosen plane; the children's boxes are
                // their bins', their centroid bounds gathered on the way.
                const Box4* ab = &bins[std::size_t(best_axis) * nb];
                Box4 lb, rb, lc, rc;
                for (int k = 0; k < best_split; ++k) lb.expand(ab[k]);
                for (int k = best_split; k < nbins; ++k) rb.expand(ab[k]);
                // Lomuto's partition without a branch: [begin, l) goes left,
                // [l, i) right; swapping a right-going ref with the first
                // right one keeps that, so every ref swaps (the sides of a
                // node's refs are a coin toss to the branch predictor).
                std::uint32_t l = task.begin;
                for (std::uint32_t i = task.begin; i < task.end; ++i) {
                    alignas(16) int k[4];
                    const Ref r = refs[i];
                    bin(r, k);
                    const bool goes_left = k[best_axis] < best_split;
                    const V4 c = V4::load(&r.c.x);
                    lc.expand_if(goes_left, c);
                    rc.expand_if(!goes_left, c);
                    refs[i] = refs[l];
                    refs[l] = r;
                    l += goes_left ? 1u : 0u;
                }
                mid = l;
                left.box = lb.aabb();
                right.box = rb.aabb();
                left.cbox = lc.aabb();
                right.cbox = rc.aabb();
                bounded = true;
            } else if (must_split) {
                // All centroids equal (or no plane helps): halve by index.
                mid = task.begin + count / 2;
            }
        }
        if (mid == 0 || mid == task.begin || mid == task.end) return false;
        left.end = right.begin = mid;
        if (!bounded) {
            bounds_of(refs, boxes, left.begin, left.end, left.box, left.cbox);
            bounds_of(refs, boxes, right.begin, right.end, right.box, right.cbox);
        }
        return true;
    }

private:
    std::span<const Aabb> boxes;
    const BvhSettings& config;
    std::vector<Ref>& refs;
    std::size_t nb;
    std::vector<Box4> bins;  // per axis
    std::vector<std::uint32_t> bin_count;
    std::vector<double> right_area;
    std::vector<std::uint32_t> right_count;
};

// What one build's threads share: the count of primitives in finished
// leaves (for progress), the deepest task, and the callback.
struct BuildProgress {
    static constexpr std::uint64_t report_every = 1 << 16;
    const ProgressFn& progress;
    double n;                               // primitives in all
    std::atomic<std::uint64_t> placed = 0;  // primitives in finished leaves
    std::uint64_t reported = 0;             // placed at the last report (the reporting thread's)
    std::atomic<int> max_task_depth = 0;
};

// Builds the subtree of root into nodes, whose entry root.node it fills
// (the children it adds go at the end). Nodes of at most defer_below
// primitives are not built but left in deferred. Only the calling thread
// reports (report: it is the first thread).
void build_subtree(Splitter& splitter, const Task& root, std::vector<BvhNode>& nodes, std::uint32_t defer_below,
                   std::vector<Task>* deferred, bool report, const std::atomic<bool>& stop, BuildProgress& shared) {
    constexpr std::uint64_t report_every = BuildProgress::report_every;
    const ProgressFn& progress = shared.progress;
    std::vector<Task> work{root};
    int deepest = 0;
    std::uint64_t mine = 0;  // placed by this call, not yet in shared.placed
    while (!work.empty() && !stop.load(std::memory_order_relaxed)) {
        Task task = work.back();
        work.pop_back();
        const std::uint32_t count = task.end - task.begin;
        if (count <= defer_below) {
            deferred->push_back(task);
            continue;
        }
        deepest = std::max(deepest, task.depth);
        // Large nodes report too: the first splits of a 10^8-object build take
        // seconds each before any leaf is placed (and a signal waits for a report).
        if (report && progress && count >= report_every)
            progress("building the BVH", double(shared.placed.load()) / shared.n);
        Task left, right;
        if (!splitter.split(task, nodes[task.node], left, right)) {
            // Counted here, shared now and then: one shared counter
            // bumped by every leaf of two threads cost a third of the time.
            mine += count;
            if (mine >= report_every / 16) {
                const std::uint64_t now = shared.placed.fetch_add(mine) + mine;
                mine = 0;
                if (report && progress && now - shared.reported >= report_every) {
                    shared.reported = now;
                    progress("building the BVH", double(now) / shared.n);
                }
            }
            continue;
        }
        const auto child = std::uint32_t(nodes.size());
        nodes[task.node].index = child;
        nodes[task.node].count = 0;
        nodes.push_back({});
        nodes.push_back({});
        left.node = child;
        right.node = child + 1;
        work.push_back(right);
        work.push_back(left);
    }
    shared.placed += mine;
    int seen = shared.max_task_depth.load();
    while (deepest > seen && !shared.max_task_depth.compare_exchange_weak(seen, deepest)) {}
}

// Builds the deferred subtrees side by side on threads threads, each into
// parts[k] (its root at parts[k][0]); an exception stops them all, and
// run_workers rethrows the first.
void build_parts(std::span<const Aabb> boxes, const BvhSettings& config, std::vector<Ref>& refs,
                 const std::vector<Task>& deferred, std::vector<std::vector<BvhNode>>& parts, int threads,
                 std::atomic<bool>& stop, BuildProgress& shared) {
    std::atomic<std::size_t> next = 0;
    auto worker = [&](bool first) {
        try {
            Splitter splitter(boxes, config, refs);
            for (std::size_t k; (k = next.fetch_add(1)) < deferred.size() && !stop.load();) {
                Task t = deferred[k];
                t.node = 0;
                parts[k].push_back({});
                build_subtree(splitter, t, parts[k], 0, nullptr, first, stop, shared);
            }
            // Once more at the end of this thread's share (the others'
            // leaves counted so far), so a build of few large subtrees
            // still hears from the callback while it runs side by side.
            if (first && shared.progress && !stop.load())
                shared.progress("building the BVH", double(shared.placed.load()) / shared.n);
        } catch (...) {  // a progress callback's (a signal), or memory: the other workers stop too
            stop = true;
            throw;
        }
    };
    run_workers(threads, [&](int k) { worker(k == 0); });
}

// Each part's root goes where its task was; the rest after the nodes so
// far, local node j (j >= 1) at base + j - 1. Each part is freed once
// copied: the peak holds one part twice, not all.
void append_parts(std::vector<BvhNode>& nodes, const std::vector<Task>& deferred,
                  std::vector<std::vector<BvhNode>>& parts) {
    for (std::size_t k = 0; k < parts.size(); ++k) {
        const auto base = std::uint32_t(nodes.size());
        auto moved = [&](BvhNode b) {
            if (!b.leaf()) b.index = b.index - 1 + base;
            return b;
        };
        nodes[deferred[k].node] = moved(parts[k][0]);
        for (std::size_t j = 1; j < parts[k].size(); ++j) nodes.push_back(moved(parts[k][j]));
        parts[k] = {};
    }
}

}  // namespace

Bvh::Bvh(std::span<const Aabb> boxes, const BvhSettings& config, const ProgressFn& progress) {
    const auto n = std::uint32_t(boxes.size());
    if (n == 0) return;
    RT_CHECK(config.max_leaf >= 1 && config.block >= 1 && config.bins >= 2 && config.median_below >= 1 &&
             config.median_below <= 32 && config.threads >= 0);
    RT_CHECK(boxes.size() < (std::size_t(1) << 31));
    // One spare entry: the last ref's vector load reads 4 bytes past it.
    std::vector<Ref> refs(std::size_t(n) + 1);
    for (std::uint32_t i = 0; i < n; ++i) refs[i] = {boxes[i].centroid(), i};
    const int threads = worker_count(config.threads);
    BuildProgress shared{progress, double(n)};

    // The top of the tree on this thread; with more threads, subtrees of at
    // most n / (8 threads) primitives (enough of them to share out unevenly
    // sized ones) are built side by side, each into nodes of its own, and
    // appended in a fixed order: the tree is the same for any thread count.
    nodes_.reserve(2 * std::size_t(n));
    nodes_.push_back({});
    Task root{0, 0, n, 1, {}, {}};
    bounds_of(refs, boxes, 0, n, root.box, root.cbox);
    const bool parallel = threads > 1 && n >= parallel_from;
    std::vector<Task> deferred;
    std::atomic<bool> stop = false;
    Splitter top(boxes, config, refs);
    build_subtree(top, root, nodes_, parallel ? n / std::uint32_t(8 * threads) : 0, &deferred, true, stop, shared);
    if (!deferred.empty()) {
        // Largest first, so the last subtrees to start are small.
        std::stable_sort(deferred.begin(), deferred.end(),
                         [](const Task& a, const Task& b) { return a.end - a.begin > b.end - b.begin; });
        std::vector<std::vector<BvhNode>> parts(deferred.size());
        build_parts(boxes, config, refs, deferred, parts, threads, stop, shared);
        append_parts(nodes_, deferred, parts);
    }
    // No shrink_to_fit: the reserve beyond size() was never touched (no resident
    // memory), and the copy would double the nodes at the peak.
    RT_CHECK(shared.max_task_depth.load() <= max_depth);  // what the traversal stack holds (see median_below)
    prims_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) prims_[i] = refs[i].prim;
}
}  // namespace rt
