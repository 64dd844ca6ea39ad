#pragma once
// What this process may still allocate, and what it has used: the probes
// behind the memory check (scene/memory_estimate.h) and --stats' peak.
#include <cstdint>
#include <string>

namespace rt {

struct MemoryLimit {
    std::uint64_t bytes = UINT64_MAX;  // what is left under the tightest limit that applies
    std::string source =
        "(no limit)";  // which limit: "of physical memory", "under its address-space limit (RLIMIT_AS, ...)", ...
};

// On Linux the least of physical memory, RLIMIT_AS and the cgroup's memory
// limit (v2 memory.max or v1 memory.limit_in_bytes), less what the process
// already uses against each; on Windows the smaller of physical memory and
// the free address space (GlobalMemoryStatusEx).
MemoryLimit memory_limit();

// The peak resident memory of this process so far, in bytes (Linux: VmHWM;
// Windows: PeakWorkingSetSize); 0 where unknown. The renderer's own figure:
// a parent's getrusage would report the parent's size for a small child.
std::uint64_t peak_resident_bytes();

// "1.5 GB", "320 MB": for messages.
std::string format_bytes(std::uint64_t bytes);

}  // namespace rt
