#pragma once
// Scene files: TOML (see scenes/README.md for every key). Every problem throws
// InputError with the file, line and column, what is wrong and what is allowed.
#include <atomic>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

// A scene file's two parts: what to render, and the settings its [render]
// table gives for rendering it (the command line and the window's keys
// change a copy; the scene never holds them).
struct SceneFile {
    Scene scene;
    SceneSettings render;
    std::vector<Warning> warnings;  // what loads but may not render as meant (an .mtl statement not read, ...)
};

// Reads and validates a scene file. The scene is not prepared: apply
// overrides (counts, sizes) first, then call Scene::prepare(). Mesh files
// are read polling cancel: raised, it throws Cancelled.
SceneFile load_scene(const std::string& path, const std::atomic<bool>* cancel = nullptr);

// The same from text; `source` names it in error messages.
SceneFile parse_scene(std::string_view text, const std::string& source, const std::atomic<bool>* cancel = nullptr);

}  // namespace rt
