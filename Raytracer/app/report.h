#pragma once
// What --stats prints: the scene, the settings used, the structure built,
// the times and the ray counts, then one "raw" line of exact figures for
// the benchmark scripts (bench/sweep.py, bench/scale.py and others read it).
#include <cstdint>
#include <string>
#include <vector>

#include "base/stats.h"
#include "io/scene_loader.h"

namespace rt::app {

// samples: adaptive sampling's samples per pixel (empty: every pixel took spp).
void print_stats(const Scene& scene, const SceneSettings& settings, const RayStats& stats, double seconds,
                 double load_ms, double build_ms, const std::vector<std::uint32_t>& samples = {});

// The headless progress line's figures after `elapsed` seconds with
// tiles_done of tiles rendered: the share done and the seconds left (never
// below 0). A time budget (deadline > 0, the seconds its render has) counts
// by the clock, since its passes are not known ahead (a switch of method
// adds some); an error target's tiles are an upper bound, and a switch can
// pass it too (open_ended): the share stays below 1 until the render ends.
struct ProgressFigures {
    double share = 0.0;  // 0 to 1
    double left = 0.0;   // seconds
};
ProgressFigures progress_figures(int tiles_done, int tiles, double elapsed, double deadline, bool open_ended);

// The widest x86 vector extension this build was compiled for (RT_NATIVE=ON
// gives this machine's); the benchmarks record it beside every figure.
const char* instruction_set();
// instruction_set() and how the dispatcher chose it (app/isa.h):
// "avx2 (the widest copy this CPU runs)", "sse2 (from --isa)".
std::string isa_text();

}  // namespace rt::app
