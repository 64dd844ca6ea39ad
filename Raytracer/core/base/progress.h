#pragma once
// Reports from long work (generating and building a scene of millions of
// objects). Called on the working thread now and then, not per item: stage
// names what runs, fraction is in [0, 1]. The callback may throw (Cancelled,
// on a signal) to stop the work, which then leaves its result unusable.
#include <functional>

namespace rt {

using ProgressFn = std::function<void(const char* stage, double fraction)>;

}  // namespace rt
