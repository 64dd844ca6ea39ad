#include "io/setting_table.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "io/names.h"
#include "sampling/sampler.h"

namespace rt {

namespace {

// A row for an int member m of the settings.
#define RT_INT(m) \
    [](const SceneSettings& s) { return std::int64_t(s.m); }, [](SceneSettings& s, std::int64_t v) { s.m = int(v); }
#define RT_REAL(m) [](const SceneSettings& s) { return s.m; }, [](SceneSettings& s, float v) { s.m = v; }

const IntegerSetting integers[] = {
    {"width", "--width", 1, 16384, "image width in pixels", RT_INT(width)},
    {"height", "--height", 1, 16384, "image height in pixels", RT_INT(height)},
    {"spp", "--spp", 1, 65536, "samples per pixel (placed by --sampler; with --noise the most a pixel takes)",
     RT_INT(spp)},
    {"max_depth", "--depth", 0, 64, "whitted: maximum mirror and glass depth", RT_INT(max_depth)},
    {"max_bounces", "--max-bounces", 0, 1024,
     "path: most bounces after the camera ray (default 64); the last one's ray still sees the sky, and lights after a "
     "mirror or glass (Mitsuba 3's max_depth = this + 2)",
     RT_INT(max_bounces)},
    {"roulette_from", nullptr, 0, 1024, "path: Russian roulette from this bounce on", RT_INT(roulette_from)},
    {"seed", "--seed", 0, std::numeric_limits<std::int64_t>::max(),
     "seed of every random number (same seed, same image)", [](const SceneSettings& s) { return std::int64_t(s.seed); },
     [](SceneSettings& s, std::int64_t v) { s.seed = std::uint64_t(v); }},
    {"light_samples", "--light-samples", 1, 4096, "shadow samples per area light per shading point (stratified)",
     RT_INT(light_samples)},
    {nullptr, "--threads", 0, 1024, "threads for the render and the BVH builds (0 = all hardware threads)",
     [](const SceneSettings& s) { return std::int64_t(s.threads); },
     [](SceneSettings& s, std::int64_t v) { s.threads = s.bvh.threads = int(v); }},
    {nullptr, "--leaf", 1, 64, "most objects per BVH leaf (default 4)",
     [](const SceneSettings& s) { return std::int64_t(s.bvh.max_leaf); },
     [](SceneSettings& s, std::int64_t v) { s.bvh.max_leaf = int(v); }},
};

const RealSetting reals[] = {
    {"clamp", "--clamp", 0.0f, 1e30f,
     "path: the largest radiance one contribution after the first bounce may add (fewer bright specks, darker "
     "caustics: biased); 0, the default, is off",
     RT_REAL(clamp)},
    {"noise", "--noise", 0.0f, 1e30f,
     "adaptive sampling: a pixel stops once its estimated relative error is below this (e.g. 0.02), or at --spp; "
     "needs a progressive sampler (--sampler sobol or random)",
     RT_REAL(noise)},
    {"time", "--time", 0.0f, 1e6f,
     "render to a time budget in seconds (pilots included): the renderer chooses the integrator, light samples "
     "and light strategy from pilot renders, renders until the time, and switches method once where its measured "
     "error is over twice the prediction; not with --error, --integrator, --spp, --light-samples, "
     "--light-strategy, --sampler or --noise",
     RT_REAL(time)},
    {"error", "--error", 0.0f, 1.0f,
     "render to an error target, the relative RMSE (e.g. 0.01): the method the pilots predict cheapest, rendered "
     "until its running estimate meets the target (switching method once, as --time); not with --time or the "
     "options --time excludes",
     RT_REAL(error)},
    {"min_weight", nullptr, 0.0f, 1.0f,
     "glass, mirrors: a branch carrying less than this share of its pixel is not traced", RT_REAL(min_weight)},
};

#undef RT_INT
#undef RT_REAL

// 1e30 rather than 1e+30; other values as %g prints them.
std::string number_text(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    std::string s = text;
    if (const auto e = s.find("e+"); e != std::string::npos) s.erase(e + 1, 1);
    return s;
}

}  // namespace

std::span<const IntegerSetting> integer_settings() { return integers; }
std::span<const RealSetting> real_settings() { return reals; }

std::string range_text(const IntegerSetting& s) {
    return "[" + std::to_string(s.min) + ", " + std::to_string(s.max) + "]";
}
std::string range_text(const RealSetting& s) {
    return "[" + number_text(double(s.min)) + ", " + number_text(double(s.max)) + "]";
}

std::string settings_conflict(const SceneSettings& s) {
    if (s.time > 0.0f && s.error > 0.0f) return "a time budget and an error target do not go together: give one";
    if (s.noise > 0.0f && !progressive(s.sampler))
        return std::string("adaptive sampling needs a progressive sampler (sobol or random), not ") + name(s.sampler);
    return {};
}

}  // namespace rt
