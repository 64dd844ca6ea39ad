#pragma once
// Text about a loaded scene for the person reading it (--stats and the
// window's H): what a scene file leaves unsaid, such as a mesh's size.
#include <string>
#include <vector>

#include "scene/scene.h"

namespace rt::app {

// "models/bunny.obj: 69451 triangles, its own bounds [-0.0947, 0.0330, -0.0619]
// to [...] (0.156 x 0.154 x 0.121); 1 instance, in the world [...] to [...]".
std::string mesh_bounds_text(const Scene::MeshPlacement& placement);

// One warning per one-sided rectangular light whose front (the side edge1 x
// edge2 points to) no other object's bounds reach: it lights nothing. An
// unbounded object (a plane) counts as reached unless it lies wholly behind.
std::vector<std::string> lights_facing_nothing(const Scene& scene);

}  // namespace rt::app
