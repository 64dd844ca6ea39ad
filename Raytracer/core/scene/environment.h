#pragma once
// An environment light: radiance from every direction, read from a
// latitude-longitude (equirectangular) image, sampled in proportion to its
// luminance times sin(theta) by a piecewise-constant 2-D distribution over
// the texels (pbrt-v4's image infinite light, section 12.5.2, without the
// equal-area map). Its radiance is the nearest texel's, constant over each
// texel as the density is, so a constant map is sampled exactly in
// proportion to solid angle times the cosine's share it lights.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "math/distribution.h"
#include "scene/texture.h"

namespace rt {

class Environment {
public:
    // image: the map, row 0 at the top (+y); strength scales its radiance;
    // rotate: degrees about +y, turning +x toward -z (the map's u = 0.25
    // column, +z, moves toward +x for a positive angle).
    Environment(std::shared_ptr<const TextureImage> image, float strength, float rotate_degrees)
        : image_(std::move(image)),
          strength_(strength),
          dist_(weights(*image_), std::size_t(image_->width), std::size_t(image_->height)) {
        const double r = double(rotate_degrees) * std::numbers::pi / 180.0;
        cos_ = float(std::cos(r));
        sin_ = float(std::sin(r));
    }

    // The radiance arriving along -dir (seen looking toward unit dir).
    glm::vec3 radiance(const glm::vec3& dir) const {
        const glm::vec3 d = to_map(dir);
        return texel(d) * strength_;
    }

    // A direction toward the map for u in [0, 1)^2, with its density per
    // steradian; false where there is none (a map of no light).
    bool sample(const glm::vec2& u, glm::vec3& dir, float& pdf) const {
        std::size_t cx = 0, cy = 0;
        float p = 0.0f;
        const glm::vec2 xy = dist_.sample(u, cx, cy, p);
        const double phi = 2.0 * std::numbers::pi * double(xy.x), theta = std::numbers::pi * double(xy.y);
        const double s = std::sin(theta);
        if (!(p > 0.0f) || !(s > 0.0)) return false;
        dir = from_map(glm::vec3(float(s * std::cos(phi)), float(std::cos(theta)), float(s * std::sin(phi))));
        pdf = float(double(p) / (2.0 * std::numbers::pi * std::numbers::pi * s));
        return pdf > 0.0f && pdf < INFINITY;
    }

    // The density with which sample() picks unit dir, per steradian.
    float pdf(const glm::vec3& dir) const {
        const glm::vec3 d = to_map(dir);
        std::size_t cx = 0, cy = 0;
        const double s = cell(d, cx, cy);
        if (!(s > 0.0)) return 0.0f;
        return float(double(dist_.pdf(cx, cy)) / (2.0 * std::numbers::pi * std::numbers::pi * s));
    }

    const TextureImage& image() const { return *image_; }
    float strength() const { return strength_; }

private:
    // The texel weights: luminance (Rec. 709) x sin(theta) at the row's centre.
    static std::vector<float> weights(const TextureImage& im) {
        std::vector<float> w(im.texels.size());
        for (int y = 0; y < im.height; ++y) {
            const float s = float(std::sin(std::numbers::pi * (double(y) + 0.5) / double(im.height)));
            for (int x = 0; x < im.width; ++x) {
                const glm::vec3& c = im.at(x, y);
                w[std::size_t(y) * std::size_t(im.width) + std::size_t(x)] =
                    std::max(0.0f, 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z) * s;
            }
        }
        return w;
    }
    // World to the map's frame (the rotation undone) and back.
    glm::vec3 to_map(const glm::vec3& d) const { return {cos_ * d.x - sin_ * d.z, d.y, sin_ * d.x + cos_ * d.z}; }
    glm::vec3 from_map(const glm::vec3& d) const { return {cos_ * d.x + sin_ * d.z, d.y, -sin_ * d.x + cos_ * d.z}; }
    // The texel of map direction d, and sin(theta) there.
    double cell(const glm::vec3& d, std::size_t& cx, std::size_t& cy) const {
        double phi = std::atan2(double(d.z), double(d.x));
        if (phi < 0.0) phi += 2.0 * std::numbers::pi;
        const double theta = std::acos(std::clamp(double(d.y), -1.0, 1.0));
        const auto w = std::size_t(image_->width), h = std::size_t(image_->height);
        cx = std::min(w - 1, std::size_t(phi / (2.0 * std::numbers::pi) * double(w)));
        cy = std::min(h - 1, std::size_t(theta / std::numbers::pi * double(h)));
        return std::sin(theta);
    }
    glm::vec3 texel(const glm::vec3& d) const {
        std::size_t cx = 0, cy = 0;
        cell(d, cx, cy);
        return image_->at(int(cx), int(cy));
    }

    std::shared_ptr<const TextureImage> image_;
    float strength_;
    Distribution2D dist_;
    float cos_ = 1.0f, sin_ = 0.0f;
};

}  // namespace rt
