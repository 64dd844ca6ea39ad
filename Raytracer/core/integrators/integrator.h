#pragma once
// How light is carried: an integrator turns camera rays into radiance. The
// film loop (render/render.h) knows this interface only, and
// make_integrator() is the one place that chooses one (pbrt-v4's
// Integrator::Create, Mitsuba 3's sample()). A third integrator is a new
// file pair here and one case in make_integrator, with its name
// (ARCHITECTURE.md; tests/integrators/test_integrator.cpp renders one).
#include <atomic>
#include <memory>

#include <glm/vec3.hpp>

#include "base/stats.h"
#include "math/ray.h"
#include "sampling/sampler.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

// Each holds what it reads for the whole render (the scene, its settings,
// whatever it precomputes from them). Aligned to a cache line: the workers
// read it all the time, and nothing they write shares its lines.
class alignas(64) Integrator {
public:
    virtual ~Integrator() = default;
    // The radiance of count (1 to packet_width, math/simd.h) camera rays traced together (a pixel's
    // samples or a row's pixels): out[k] for rays[k], whose random stream is
    // keys[k]. Each out[k] is what tracing rays[k] alone gives, bit for bit.
    virtual void radiance(const Ray* rays, const PathKey* keys, int count, glm::vec3* out, RayStats& stats) const = 0;
};

// The integrator params.integrator names, for scene (prepared), polling
// cancel (when given) wherever one camera ray's work can grow long. All
// three must outlive it.
std::unique_ptr<Integrator> make_integrator(const Scene& scene, const RenderSettings& params,
                                            const std::atomic<bool>* cancel = nullptr);

}  // namespace rt
