#pragma once
// Origins of secondary rays: Ray Tracing Gems ch. 6, "A Fast and Robust Method
// for Avoiding Self-Intersection" (Waechter and Binder). The hit point moves
// along the normal by a fixed number of float ulps, so the step scales with the
// point's magnitude: large enough to clear the rounding of the hit point far
// from the origin, small enough (about 1e-5 near the origin, 1.5e-5 relative
// far from it) not to jump over thin gaps. A fixed epsilon does one or the other.
#include <bit>
#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

namespace rt {

// n: unit normal on the side the new ray leaves toward.
inline glm::vec3 offset_origin(const glm::vec3& p, const glm::vec3& n) {
    constexpr float near_origin = 1.0f / 32.0f;  // below this, ulps are too small: step in absolute terms
    constexpr float float_scale = 1.0f / 65536.0f;
    constexpr float int_scale = 256.0f;
    glm::vec3 out;
    for (int a = 0; a < 3; ++a) {
        const std::int32_t step = std::int32_t(int_scale * n[a]);
        const std::int32_t bits = std::bit_cast<std::int32_t>(p[a]);
        const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -step : step));
        out[a] = std::fabs(p[a]) < near_origin ? p[a] + float_scale * n[a] : moved;
    }
    return out;
}

}  // namespace rt
