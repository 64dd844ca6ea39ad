#pragma once
// The command line: parsed into plain Options, then applied over a loaded scene.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/exr.h"
#include "io/names.h"
#include "io/scene_loader.h"
#include "scene/scene.h"

namespace rt::app {

struct Options {
    std::string scene;                                  // path or name; empty = scenes/default
    std::vector<std::optional<std::int64_t>> integers;  // by row of integer_settings() (io/setting_table.h)
    std::vector<std::optional<float>> reals;            // by row of real_settings()
    std::optional<int> spheres;                         // count of each [[random_spheres]] entry
    std::optional<Projection> camera;
    std::optional<Structure> structure;
    std::optional<BvhBuilder> builder;
    std::optional<LightStrategy> light_strategy;
    std::optional<SamplerKind> sampler;
    std::optional<IntegratorKind> integrator;
    std::string samples_map;         // adaptive sampling: a PNG heat map of the samples each pixel took
    std::string slice;               // "K/N": render the K-th of N ranges of the samples to a PFM of sums (slices.h)
    std::vector<std::string> merge;  // slices to join into --output (no scene is rendered)
    std::string output;              // .png, .pfm or .exr; empty = <scene name>.png in the working directory
    ExrPixel exr = ExrPixel::Float;  // --exr-type: how an .exr output stores each channel
    bool headless = false;           // never open a window
    bool exit_when_done = false;     // window: close and exit 0 once the last pass is shown (saving it to output)
    bool stats = false;              // print counters and times
    bool explain = false;            // --time, --error: print the candidates weighed
    bool help = false;               // --help was given (already printed)
};

// "raytracer 0.1 (commit abc1234), built Release with GCC 12.2.0, flags: ...".
std::string version_text();

// Parses argv. Throws InputError (file "<command line>") naming the option and
// the reason for a bad value; --help prints the usage and sets help.
Options parse_options(int argc, const char* const* argv);

// Applies the overrides to the file's settings, its scene's camera and its
// random-spheres counts. Throws InputError for --spheres on a scene without
// a generator.
void apply_options(const Options& options, SceneFile& file);

// Finds a scene file: the path as given, with ".toml" appended, or by name in
// the scenes/ folder next to the executable (or its parents, or the install
// prefix's share/raytracer/scenes). Throws InputError when none exists.
std::string resolve_scene(const std::string& name_or_path, const std::string& argv0);

}  // namespace rt::app
