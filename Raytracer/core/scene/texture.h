#pragma once
// Textures: a colour that varies over a surface, looked up by the surface's
// (u, v) (Object::uv: analytic on spheres and planes, the OBJ's vt on
// meshes). A material's colour comes from one when Material::texture is set.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/ext/vector_double3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace rt {

// The sRGB transfer function's inverse (IEC 61966-2-1): an 8-bit file's
// value c / 255 to linear reflectance.
inline float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// Linear texels, row 0 the top of the picture (v = 0).
struct TextureImage {
    std::string path;  // the file it was read from (messages; --slice's scene hash)
    int width = 0, height = 0;
    std::vector<glm::vec3> texels;  // row-major
    const glm::vec3& at(int x, int y) const { return texels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

struct Texture {
    enum class Kind : std::uint8_t {
        Checker,  // cells of side 1 / scale in (u, v): a where floor(u scale) + floor(v scale) is even, else b
        Image,    // the picture repeated over (u, v) in [0, 1)^2, bilinear between texel centres
    };
    Kind kind = Kind::Checker;
    float scale = 1.0f;                         // Checker: cells per unit of u and of v, > 0
    glm::vec3 a{0.8f}, b{0.2f};                 // Checker: the two colours
    std::shared_ptr<const TextureImage> image;  // Image

    // The mean over (u, v) in [0, 1)^2: a light's power for the light picker.
    glm::vec3 mean() const {
        if (kind == Kind::Checker) return 0.5f * (a + b);
        glm::dvec3 sum(0.0);
        for (const glm::vec3& t : image->texels) sum += glm::dvec3(t);
        return glm::vec3(sum / double(image->texels.size()));
    }

    glm::vec3 eval(const glm::vec2& uv) const {
        if (kind == Kind::Checker) {
            const double cells = std::floor(double(uv.x) * scale) + std::floor(double(uv.y) * scale);
            return std::fmod(cells, 2.0) == 0.0 ? a : b;
        }
        const TextureImage& im = *image;
        // Texel (i, j)'s centre is at ((i + 0.5) / width, (j + 0.5) / height);
        // between centres the four nearest blend, wrapping at the edges.
        const double x = (double(uv.x) - std::floor(double(uv.x))) * im.width - 0.5;
        const double y = (double(uv.y) - std::floor(double(uv.y))) * im.height - 0.5;
        const double fx = std::floor(x), fy = std::floor(y);
        const float tx = float(x - fx), ty = float(y - fy);
        auto wrap = [](double i, int n) { return int(((long long)i % n + n) % n); };
        const int x0 = wrap(fx, im.width), x1 = wrap(fx + 1, im.width);
        const int y0 = wrap(fy, im.height), y1 = wrap(fy + 1, im.height);
        const glm::vec3 top = im.at(x0, y0) * (1.0f - tx) + im.at(x1, y0) * tx;
        const glm::vec3 bottom = im.at(x0, y1) * (1.0f - tx) + im.at(x1, y1) * tx;
        return top * (1.0f - ty) + bottom * ty;
    }
};

}  // namespace rt
