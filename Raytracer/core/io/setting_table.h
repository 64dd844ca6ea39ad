#pragma once
// The numbers of a scene's [render] table and of the command line, one row
// each: the file's key, the option, the admitted range and the help line.
// The loader (io/scene_loader.cpp) and the options (app/options.cpp) both
// read them here, so a setting's range and meaning are written once.
#include <cstdint>
#include <span>
#include <string>

#include "scene/settings.h"

namespace rt {

struct IntegerSetting {
    const char* key;        // in [render]; nullptr: on the command line only
    const char* flag;       // on the command line; nullptr: in the file only
    std::int64_t min, max;  // admitted values, both included
    const char* help;       // --help's line
    std::int64_t (*get)(const SceneSettings&);
    void (*set)(SceneSettings&, std::int64_t);
};

struct RealSetting {
    const char* key;   // in [render]; nullptr: on the command line only
    const char* flag;  // on the command line; nullptr: in the file only
    float min, max;    // admitted values, both included (NaN is not admitted)
    const char* help;  // --help's line
    float (*get)(const SceneSettings&);
    void (*set)(SceneSettings&, float);
};

// Whether v is in row's range (NaN is not).
inline bool admits(const RealSetting& row, float v) { return v >= row.min && v <= row.max; }

std::span<const IntegerSetting> integer_settings();
std::span<const RealSetting> real_settings();

// "[0, 1e30]": a row's range as the messages print it.
std::string range_text(const IntegerSetting& s);
std::string range_text(const RealSetting& s);

// Why settings that are each in range do not go together, or "" when they
// do: adaptive sampling (noise > 0) needs a progressive sampler; a time
// budget and an error target exclude each other. The loader
// and the command line each say where the conflict came from.
std::string settings_conflict(const SceneSettings& s);

}  // namespace rt
