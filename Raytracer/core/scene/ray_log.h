#pragma once
// A record of every query the aggregate answers, for replaying the same rays
// elsewhere (bench/peer.cpp traces them through Embree). It is a build of
// the aggregate, not a switch in it: scene/aggregate.cpp compiled with
// RT_RAY_LOG=1 (bench/CMakeLists.txt, the peer's copy, linked before the
// core) records; the renderer's own build has no log and its queries test
// nothing for one. log_rays is defined only in the recording build.
#include <vector>

#include "math/ray.h"

namespace rt {

struct LoggedRay {
    Ray ray;
    float tmax;   // search bound
    bool shadow;  // any-hit (occluded) rather than closest-hit
};

// Appends every later query of any aggregate to log (nullptr stops). Not
// thread-safe: record with render.threads = 1.
void log_rays(std::vector<LoggedRay>* log);

}  // namespace rt
