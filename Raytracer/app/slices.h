#pragma once
// Renders that outgrow one machine: --slice K/N renders the K-th of N
// contiguous ranges of the samples per pixel (the same samples the unsliced
// render takes: every sampler draws sample s the same way whatever the
// range) to a PFM of linear sums, with a sidecar OUT.pfm.slice naming what it
// belongs to; --merge joins the slices of one render into its image.
#include <cstdint>
#include <string>
#include <vector>

#include "image.h"
#include "scene.h"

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
};

// The scene's hash for SliceInfo::scene: its file and its settings after the
// command line (size, samples, sampler, seed, depth, light sampling, camera,
// structure-independent: the structure and threads do not change a pixel).
std::uint64_t scene_hash(const std::string& scene_path, const Scene& scene);

// Writes sums (the slice's linear radiance sums) to path (.pfm) and the
// sidecar path + ".slice", each whole or not at all.
void write_slice(const std::string& path, const Image& sums, const SliceInfo& info);

// Reads the slices, refuses those that do not belong together (another
// scene or settings, a missing or repeated slice, another size), adds their
// sums in slice order and writes the mean to output (.png or .pfm).
// Returns what it merged, for the message.
SliceInfo merge_slices(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace rt::app
