#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace rt {

unsigned char encode_channel(float linear, const ToneMap& tm) {
    if (!(linear > 0.0f)) return 0;  // also NaN
    const float v = std::pow(linear, 1.0f / tm.gamma) / tm.white;
    return (unsigned char)(std::min(v, 1.0f) * 255.0f + 0.5f);
}

}  // namespace rt
