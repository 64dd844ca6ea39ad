#pragma once
// Renders that outgrow one machine: --slice K/N renders the K-th of N
// contiguous ranges of the samples per pixel (the same samples the unsliced
// render takes: every sampler draws sample s the same way whatever the
// range) to a PFM of linear sums, with a sidecar OUT.pfm.slice naming what it
// belongs to; --merge joins the slices of one render into its image.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "io/image_file.h"
#include "scene/scene.h"

namespace rt::app {

struct Slice {
    int k = 0, n = 0;  // slice k of n, 1 <= k <= n; n = 0: not sliced
};

// "K/N" as a Slice; throws InputError for anything else.
Slice parse_slice(const std::string& text);

// Samples [first, last) of slice s over spp samples: floor((k - 1) spp / n)
// to floor(k spp / n), so the N ranges cover [0, spp) once.
void slice_range(int spp, Slice s, int& first, int& last);

// What a slice's sidecar records: what must agree for slices to merge.
struct SliceInfo {
    std::uint64_t scene = 0;  // FNV-1a of the scene file's bytes and every setting that changes the image
    int k = 0, n = 0, first = 0, last = 0, spp = 0, width = 0, height = 0;
    float white = 1.0f, gamma = 2.2f;  // the PNG encoding of the merged image
    std::uint64_t pixels = 0;          // FNV-1a of the PFM's floats: the sidecar and its PFM are one run's pair
};

// The scene's hash for SliceInfo::scene: its file, its meshes' files and
// every setting after the command line that changes a pixel (size, samples,
// sampler, seed, integrator and its bounds, depth, light sampling, camera,
// tone map; not the structure and threads, which change no pixel).
std::uint64_t scene_hash(const std::string& scene_path, const Scene& scene, const SceneSettings& settings);

// Writes sums (the slice's linear radiance sums) to path (.pfm) and the
// sidecar path + ".slice" (with the sums' hash), each whole or not at all;
// Cancelled when cancel is raised before both are written.
void write_slice(const std::string& path, const Image& sums, SliceInfo info, const std::atomic<bool>* cancel = nullptr);

// Reads the slices, refuses those that do not belong together (another
// scene or settings, a missing or repeated slice, another size, a PFM that
// is not its sidecar's), an output that is one of them, a malformed sidecar
// or PFM (checked before allocating, then the memory check), a negative,
// infinite or NaN sum; adds their sums in slice order and writes the mean to
// output (.png, .pfm, or .exr stored as exr says). Slices are .pfm or .exr
// files (32-bit float sums, write_slice's). Reads only regular files (a FIFO is refused, never
// waited on) and polls cancel (Cancelled). Returns what it merged.
SliceInfo merge_slices(const std::vector<std::string>& inputs, const std::string& output,
                       const std::atomic<bool>* cancel = nullptr, ExrPixel exr = ExrPixel::Float);

}  // namespace rt::app
