#include "bvh/bvh.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace rt {

int Bvh::depth() const {
    if (nodes_.empty()) return 0;
    int deepest = 0;
    std::vector<std::pair<std::uint32_t, int>> stack{{0u, 1}};
    while (!stack.empty()) {
        const auto [i, d] = stack.back();
        stack.pop_back();
        deepest = std::max(deepest, d);
        if (!nodes_[i].leaf()) {
            stack.push_back({nodes_[i].index, d + 1});
            stack.push_back({nodes_[i].index + 1, d + 1});
        }
    }
    return deepest;
}

double Bvh::sah_cost(float traversal_cost) const {
    if (nodes_.empty()) return 0.0;
    const double root = nodes_[0].box.area_double();
    if (!(root > 0.0) || !std::isfinite(root)) return 0.0;
    double cost = 0.0;
    for (const BvhNode& n : nodes_)
        cost += n.box.area_double() / root * (n.leaf() ? double(n.count) : double(traversal_cost));
    return cost;
}

}  // namespace rt
