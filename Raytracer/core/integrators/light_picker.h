#pragma once
// Which light a light sample goes to: chosen by power, with a floor. Built
// once per render, for the path tracer (integrators/path.h).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace rt {

// The scene's lights by power (point lights, then area lights, in the
// scene's order), for choosing one per light sample. Each light of positive
// power has probability (1 - e) power / total + e / n (n such lights, e =
// 1/16): by power alone, a lamp in a closed room beside a sun outside had a
// share below float's 2^-24 and was never chosen (the room rendered black,
// a biased estimate); the floor keeps every share far above the sampler's
// float resolution, and the estimate divides by the same probability.
class LightPicker {
public:
    static constexpr double uniform_part = 1.0 / 16.0;

    explicit LightPicker(const Scene& scene) : points_(scene.point_lights.size()) {
        std::vector<double> power;
        for (const PointLight& l : scene.point_lights)
            power.push_back(4.0 * std::numbers::pi * double(l.intensity) * double(mean(l.color)));
        for (const AreaLight& l : scene.area_lights) {
            const double area =
                l.rect() ? double(l.rect()->area()) * (l.two_sided ? 2.0 : 1.0) : double(l.sphere()->area());
            const glm::vec3 radiance =
                l.texture < 0 ? l.radiance : l.radiance * scene.textures[std::size_t(l.texture)].mean();
            power.push_back(std::numbers::pi * area * double(mean(radiance)));
        }
        double total = 0.0;
        std::size_t lit = 0;
        for (double p : power)
            if (p > 0.0) total += p, ++lit;
        cdf_.assign(power.size() + 1, 0.0);
        if (lit == 0) return;
        const bool by_power = total > 0.0 && std::isfinite(total);
        double sum = 0.0;
        for (std::size_t i = 0; i < power.size(); ++i) {
            if (power[i] > 0.0)
                sum +=
                    by_power ? (1.0 - uniform_part) * power[i] / total + uniform_part / double(lit) : 1.0 / double(lit);
            cdf_[i + 1] = sum;
        }
        for (double& c : cdf_) c /= sum;
        cdf_.back() = 1.0;
        any_ = true;
    }
    bool empty() const { return !any_; }
    std::size_t points() const { return points_; }
    float prob(std::size_t i) const { return float(cdf_[i + 1] - cdf_[i]); }
    // The light whose share of [0, 1) holds u, with u remapped to [0, 1)
    // inside that share (so a stratified u stays stratified for the light's own sample).
    std::size_t pick(float& u) const {
        const double x = double(u);
        const auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), x);
        std::size_t i = std::min(std::size_t(it - cdf_.begin()) - 1, cdf_.size() - 2);
        while (!(cdf_[i + 1] > cdf_[i]) && i + 1 < cdf_.size() - 1) ++i;  // never a light of no power
        u = std::min(float((x - cdf_[i]) / (cdf_[i + 1] - cdf_[i])), 0x1.fffffep-1f);
        if (!(u >= 0.0f)) u = 0.0f;
        return i;
    }

private:
    static float mean(const glm::vec3& c) { return (c.x + c.y + c.z) / 3.0f; }

    std::vector<double> cdf_;  // cdf_[i]: the probability of the lights before i
    std::size_t points_;
    bool any_ = false;
};

}  // namespace rt
