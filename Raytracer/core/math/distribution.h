#pragma once
// Piecewise-constant distributions (pbrt-v4 section A.5): a 1-D one over n
// equal cells of [0, 1) with given weights, sampled by inverting its CDF, and
// the 2-D one built from them over a grid (a marginal over rows, a
// conditional in each row), as environment maps are sampled.
#include <algorithm>
#include <cstddef>
#include <vector>

#include <glm/vec2.hpp>

namespace rt {

class Distribution1D {
public:
    // weights: >= 0 and finite; all zero is taken as all equal.
    explicit Distribution1D(const std::vector<float>& weights) : n_(weights.size()), cdf_(weights.size() + 1, 0.0) {
        for (std::size_t i = 0; i < n_; ++i) cdf_[i + 1] = cdf_[i] + double(weights[i]);
        total_ = cdf_[n_];
        if (!(total_ > 0.0))
            for (std::size_t i = 0; i <= n_; ++i) cdf_[i] = double(i);
        const double sum = cdf_[n_];
        for (double& c : cdf_) c /= sum;
    }
    std::size_t size() const { return n_; }
    double total() const { return total_; }  // the weights' sum
    // The density at cell i, per unit of [0, 1): n x its probability.
    float pdf(std::size_t i) const { return float((cdf_[i + 1] - cdf_[i]) * double(n_)); }
    // x in [0, 1) from u in [0, 1), its cell and the density there.
    float sample(float u, std::size_t& cell, float& pdf_out) const {
        const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
        std::size_t i = std::size_t(std::max<std::ptrdiff_t>(0, (it - cdf_.begin()) - 1));
        i = std::min(i, n_ - 1);
        while (i + 1 < n_ && cdf_[i + 1] == cdf_[i]) ++i;  // never a cell of zero weight
        const double width = cdf_[i + 1] - cdf_[i];
        const double t = width > 0.0 ? (double(u) - cdf_[i]) / width : 0.5;
        cell = i;
        pdf_out = pdf(i);
        return std::min(float((double(i) + std::clamp(t, 0.0, 1.0)) / double(n_)), 0x1.fffffep-1f);
    }

private:
    std::size_t n_;
    std::vector<double> cdf_;  // n + 1 entries, 0 to 1
    double total_ = 0.0;
};

// Over [0, 1)^2 in w x h cells, weights row-major (h rows of w).
class Distribution2D {
public:
    Distribution2D(const std::vector<float>& weights, std::size_t w, std::size_t h) : marginal_({}) {
        std::vector<float> rows(h);
        conditional_.reserve(h);
        for (std::size_t y = 0; y < h; ++y) {
            conditional_.emplace_back(std::vector<float>(weights.begin() + std::ptrdiff_t(y * w),
                                                         weights.begin() + std::ptrdiff_t((y + 1) * w)));
            rows[y] = float(conditional_.back().total());
        }
        marginal_ = Distribution1D(rows);
    }
    // (x, y) from u, its cell, and the density per unit area of [0, 1)^2.
    glm::vec2 sample(const glm::vec2& u, std::size_t& cx, std::size_t& cy, float& pdf) const {
        float py = 0.0f, px = 0.0f;
        const float y = marginal_.sample(u.y, cy, py);
        const float x = conditional_[cy].sample(u.x, cx, px);
        pdf = px * py;
        return {x, y};
    }
    float pdf(std::size_t cx, std::size_t cy) const { return marginal_.pdf(cy) * conditional_[cy].pdf(cx); }

private:
    std::vector<Distribution1D> conditional_;
    Distribution1D marginal_;
};

}  // namespace rt
