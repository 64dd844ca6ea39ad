#pragma once
// Image files. Writers go through AtomicFile: a failed or
// interrupted write leaves no partial image and keeps the old one.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "io/exr.h"
#include "render/image.h"

namespace rt {

// Writes by extension: .png (tone-mapped 8-bit RGB), .pfm (linear 32-bit
// float RGB, bottom row first as the format requires) or .exr (linear RGB,
// exr: float or half; io/exr.h). Throws InputError naming the path and the
// reason for an unknown extension or a failed write, and Cancelled when
// cancel is raised before the file is complete. threads: the PNG encoder's
// workers, as --threads (base/parallel.h).
void write_image(const std::string& path, const Image& image, const ToneMap& tm,
                 const std::atomic<bool>* cancel = nullptr, int threads = 0, ExrPixel exr = ExrPixel::Float);

// Reads a PFM written by write_image (3 channels, little-endian), polling
// cancel (Cancelled). Throws InputError, before allocating, for a header
// whose raster does not fill the rest of the file exactly (truncated, or
// extra bytes) or is over max_bytes; only a regular file is opened.
Image read_pfm(const std::string& path, const std::atomic<bool>* cancel = nullptr,
               std::uint64_t max_bytes = UINT64_MAX);

// A linear image by extension: read_pfm's, or an OpenEXR file's R, G and B
// (io/exr.h), with read_pfm's limits. Throws InputError for another extension.
Image read_linear_image(const std::string& path, const std::atomic<bool>* cancel = nullptr,
                        std::uint64_t max_bytes = UINT64_MAX);

// True when write_image knows the path's extension (.exr only in a build
// with OpenEXR).
bool supported_image_extension(const std::string& path);
// Whether this build reads and writes OpenEXR files.
bool exr_supported();
// The words for an .exr path in a build without OpenEXR.
inline constexpr const char* no_exr_message =
    "this build has no OpenEXR: install libopenexr-dev (scripts/setup.sh does) and build again";

}  // namespace rt
