#pragma once
// The film's image: linear RGB pixels, and the tone map that turns them into
// 8-bit values for PNG files and the window.
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

namespace rt {

struct Image {
    int width = 0, height = 0;
    std::vector<glm::vec3> pixels;  // row-major, row 0 at the top, linear radiance

    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h), glm::vec3(0.0f)) {}
    glm::vec3& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
    const glm::vec3& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

struct ToneMap {
    float white = 1.0f;  // encoded value that maps to 255
    float gamma = 2.2f;  // display gamma
};

// 8-bit value of one linear channel: clamp(L^(1/gamma) / white, 0, 1) * 255,
// rounded. Negative and NaN radiance map to 0.
unsigned char encode_channel(float linear, const ToneMap& tm);

}  // namespace rt
