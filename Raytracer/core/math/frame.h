#pragma once
// An orthonormal basis around a unit vector (Duff et al., "Building an
// Orthonormal Basis, Revisited", JCGT 2017): branch-free, exact for every
// unit z, no cross product that degenerates near one axis.
#include <cmath>

#include <glm/vec3.hpp>

namespace rt {

template <class V>
inline void orthonormal_basis(const V& z, V& x, V& y) {
    using T = typename V::value_type;
    const T sign = std::copysign(T(1), z.z);
    const T a = T(-1) / (sign + z.z);
    const T b = z.x * z.y * a;
    x = V(T(1) + sign * z.x * z.x * a, sign * b, -sign * z.x);
    y = V(b, sign + z.y * z.y * a, -z.y);
}

}  // namespace rt
