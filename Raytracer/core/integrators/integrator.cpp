#include "integrators/integrator.h"

#include "integrators/path.h"
#include "integrators/whitted.h"

namespace rt {

std::unique_ptr<Integrator> make_integrator(const Scene& scene, const RenderSettings& params,
                                            const std::atomic<bool>* cancel) {
    switch (params.integrator) {
        case IntegratorKind::Whitted:
            return std::make_unique<Whitted>(scene, params, cancel);
        case IntegratorKind::Path:
            return std::make_unique<PathTracer>(scene, params);
    }
    return std::make_unique<Whitted>(scene, params, cancel);
}

}  // namespace rt
