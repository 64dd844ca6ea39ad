#include "io/texture_file.h"

#include <array>
#include <climits>
#include <vector>

#if RT_STB_HEADERS_ONLY
#define STB_IMAGE_IMPLEMENTATION
#endif
#include <stb_image.h>

#include "base/memory.h"
#include "io/input_file.h"

namespace rt {

namespace {

// srgb_to_linear of every 8-bit value, once.
const std::array<float, 256>& srgb_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[std::size_t(i)] = srgb_to_linear(float(i) / 255.0f);
        return t;
    }();
    return table;
}

}  // namespace

std::shared_ptr<TextureImage> load_texture_image(const std::string& path, const FileLoc& where,
                                                 const std::atomic<bool>* cancel) {
    auto fail = [&](const std::string& why) { throw InputError(where, "the texture image " + path + ": " + why); };
    std::vector<unsigned char> bytes;
    try {
        InputFile in(path, "the image file", cancel);
        if (in.size() > std::uintmax_t(INT_MAX)) fail("the file is larger than 2 GB");
        bytes.resize(in.size());
        if (!in.read(bytes.data(), bytes.size())) {
            in.check();
            fail("the file ended early");
        }
    } catch (const InputError& e) {
        if (e.loc().line > 0) throw;
        fail(e.message());
    }
    int w = 0, h = 0, n = 0;
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n))
        fail(std::string("not an image stb_image reads (") + stbi_failure_reason() + ")");
    if (w < 1 || h < 1 || (long long)w * h > max_texture_texels) fail("more than 16384 x 16384 texels");
    // Before anything of its size is allocated: our floats (12 bytes a
    // texel) beside stb's decoded buffer (3 bytes, or 12 for .hdr).
    const bool hdr = stbi_is_hdr_from_memory(bytes.data(), int(bytes.size())) != 0;
    const std::uint64_t need = std::uint64_t(w) * std::uint64_t(h) * (hdr ? 24u : 15u);
    if (const MemoryLimit limit = memory_limit(); need > limit.bytes)
        fail("its " + std::to_string(w) + " x " + std::to_string(h) + " texels need about " +
             std::to_string(need >> 20) + " MB, more than this process has left: " + std::to_string(limit.bytes >> 20) +
             " MB " + limit.source);
    auto image = std::make_shared<TextureImage>();
    image->path = path;
    image->width = w;
    image->height = h;
    image->texels.resize(std::size_t(w) * std::size_t(h));
    if (hdr) {
        float* f = stbi_loadf_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 3);
        if (!f) fail(std::string("cannot decode it (") + stbi_failure_reason() + ")");
        for (std::size_t i = 0; i < image->texels.size(); ++i)
            image->texels[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
        stbi_image_free(f);
    } else {
        unsigned char* c = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 3);
        if (!c) fail(std::string("cannot decode it (") + stbi_failure_reason() + ")");
        const std::array<float, 256>& lin = srgb_table();
        for (std::size_t i = 0; i < image->texels.size(); ++i)
            image->texels[i] = {lin[c[3 * i]], lin[c[3 * i + 1]], lin[c[3 * i + 2]]};
        stbi_image_free(c);
    }
    return image;
}

}  // namespace rt
