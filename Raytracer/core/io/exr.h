#pragma once
// OpenEXR images through the OpenEXR library (Debian's libopenexr-dev), in
// memory: the bytes of a file to write through AtomicFile, or of one read.
// Three channels R, G, B, linear, ZIP-compressed scanlines, row 0 at the
// top. Built only when CMake finds OpenEXR (RT_HAVE_OPENEXR); without it
// image_file.cpp refuses .exr with a message saying so.
#include <cstdint>
#include <string>
#include <vector>

#include "render/image.h"

namespace rt {

// How an EXR stores each channel: 32-bit float (every bit of the image kept)
// or 16-bit half (the nearest half; values beyond 65504 become infinity).
enum class ExrPixel : std::uint8_t { Float, Half };

#if RT_HAVE_OPENEXR
// The file's bytes. Throws InputError naming path when OpenEXR fails.
std::vector<char> encode_exr(const std::string& path, const Image& image, ExrPixel pixel);
// The image in bytes (a whole file): its R, G and B channels as floats,
// whatever their stored type. Throws InputError naming path for a file
// OpenEXR cannot read, one without R, G and B, or one whose pixels would
// take more than max_bytes as floats (checked before they are allocated).
Image decode_exr(const std::string& path, const std::vector<char>& bytes, std::uint64_t max_bytes);
#endif

}  // namespace rt
