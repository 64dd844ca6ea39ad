#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace rt {

unsigned char encode_channel(float linear, const ToneMap& tm) {
    if (!(linear > 0.0f)) return 0;  // also NaN
    const float v = std::pow(linear, 1.0f / tm.gamma) / tm.white;
    // v * 255 + 0.5 truncated: v >= 0 here, and the golden PNGs hold these bits.
    return (unsigned char)(std::min(v, 1.0f) * 255.0f + 0.5f);  // NOLINT(bugprone-incorrect-roundings)
}

}  // namespace rt
