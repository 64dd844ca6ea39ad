#include "image.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#if RT_STB_HEADERS_ONLY
#define STB_IMAGE_WRITE_IMPLEMENTATION
#endif
#include <stb_image_write.h>

#include "atomic_file.h"
#include "error.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

std::string extension(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

// stb's PNG encoder compresses in memory and hands over the whole file in one
// call; the callback keeps it (stb is C: no exception may cross it).
void collect(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    const auto* p = static_cast<const unsigned char*>(data);
    out->insert(out->end(), p, p + size);
}

void write_png(AtomicFile& file, const std::string& target, const Image& img, const ToneMap& tm) {
    std::vector<unsigned char> bytes(std::size_t(img.width) * img.height * 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) bytes[3 * i + c] = encode_channel(img.pixels[i][c], tm);
    // zlib level 1 instead of stb's 8: on the original scene's 1000 x 1000
    // image the encode takes about 80 ms instead of 110 (Xeon), for a file
    // 2.5 % larger. stb keeps the level in a global: set once, before any
    // encode, by a thread-safe static initialisation.
    static const bool fast_level = (stbi_write_png_compression_level = 1, true);
    (void)fast_level;
    std::vector<unsigned char> png;
    if (!stbi_write_png_to_func(collect, &png, img.width, img.height, 3, bytes.data(), img.width * 3) || png.empty())
        throw InputError({target}, "cannot encode the PNG image");
    file.write(png.data(), png.size());
}

void write_pfm(AtomicFile& file, const Image& img) {
    const std::string header = "PF\n" + std::to_string(img.width) + ' ' + std::to_string(img.height) + "\n-1\n";  // negative scale: little-endian
    file.write(header.data(), header.size());
    std::vector<float> row(std::size_t(img.width) * 3);
    for (int y = img.height - 1; y >= 0; --y) {
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) row[3 * std::size_t(x) + c] = img.at(x, y)[c];
        if constexpr (std::endian::native == std::endian::big)
            for (float& f : row) {
                const std::uint32_t u = std::bit_cast<std::uint32_t>(f);
                f = std::bit_cast<float>((u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24));
            }
        file.write(row.data(), row.size() * sizeof(float));
    }
}

}  // namespace

unsigned char encode_channel(float linear, const ToneMap& tm) {
    if (!(linear > 0.0f)) return 0;  // also NaN
    const float v = std::pow(linear, 1.0f / tm.gamma) / tm.white;
    return (unsigned char)(std::min(v, 1.0f) * 255.0f + 0.5f);
}

bool supported_image_extension(const std::string& path) {
    const std::string e = extension(path);
    return e == ".png" || e == ".pfm";
}

void write_image(const std::string& path, const Image& image, const ToneMap& tm, const std::atomic<bool>* cancel) {
    const std::string e = extension(path);
    if (!supported_image_extension(path))
        throw InputError({path}, "unknown image extension '" + e + "'; allowed: .png, .pfm");
    AtomicFile file(path, cancel);
    if (e == ".png") write_png(file, path, image, tm);
    else write_pfm(file, image);
    file.commit();
}

Image read_pfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError({path}, "cannot open the PFM file");
    std::string magic;
    int w = 0, h = 0;
    float scale = 0;
    in >> magic >> w >> h >> scale;
    in.get();  // the single whitespace byte before the raster
    if (magic != "PF" || w <= 0 || h <= 0 || scale >= 0.0f)
        throw InputError({path}, "not a little-endian 3-channel PFM file");
    Image img(w, h);
    std::vector<float> row(std::size_t(w) * 3);
    for (int y = h - 1; y >= 0; --y) {
        in.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
        if (!in) throw InputError({path}, "truncated PFM file");
        for (int x = 0; x < w; ++x) img.at(x, y) = {row[3 * std::size_t(x)], row[3 * std::size_t(x) + 1], row[3 * std::size_t(x) + 2]};
    }
    return img;
}

}  // namespace rt
