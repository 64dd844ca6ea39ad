#include "integrators/testing.h"

namespace rt {

glm::vec3 trace_path_debug(const PathTracer& path, const Ray& ray, PathKey key, RayStats& stats, PathDebug& debug) {
    return path.trace(ray, key, stats, &debug);
}

glm::vec3 sample_area_light(const Scene& scene, const RenderSettings& params, const AreaLight& light,
                            const SurfacePoint& sp, const glm::vec3& origin, const glm::vec2& u, LightStrategy strategy,
                            const Media& media, RayStats& stats) {
    return sample_light_view(scene, params, LightView(light, sp.p, strategy), sp, origin, u, media, stats);
}

}  // namespace rt
