#pragma once
// Text about a loaded scene for the person reading it (--stats and the
// window's H): what a scene file leaves unsaid, such as a mesh's size.
#include <string>

#include "scene.h"

namespace rt::app {

// "models/bunny.obj: 69451 triangles, its own bounds [-0.0947, 0.0330, -0.0619]
// to [...] (0.156 x 0.154 x 0.121); 1 instance, in the world [...] to [...]".
std::string mesh_bounds_text(const Scene::MeshPlacement& placement);

}  // namespace rt::app
