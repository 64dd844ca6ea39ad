#pragma once
// Image textures from files, through stb_image (Debian's libstb): PNG, JPEG,
// BMP, TGA and the other 8-bit formats it reads, decoded from sRGB to linear
// (scene/texture.h's srgb_to_linear), and Radiance .hdr, which is linear
// already. Only a regular file is opened (io/input_file.h).
#include <atomic>
#include <memory>
#include <string>

#include "base/error.h"
#include "scene/texture.h"

namespace rt {

// The most texels one image may have (16384 x 16384).
inline constexpr long long max_texture_texels = 16384ll * 16384ll;

// Throws InputError at where (the scene's key) naming path and the reason:
// missing, unreadable, not an image stb reads, or over max_texture_texels.
std::shared_ptr<TextureImage> load_texture_image(const std::string& path, const FileLoc& where,
                                                 const std::atomic<bool>* cancel = nullptr);

}  // namespace rt
