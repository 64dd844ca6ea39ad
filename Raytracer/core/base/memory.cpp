#include "base/memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#ifdef _WIN32
#define NOMINMAX
#include <windows.h>  // before psapi.h, which needs its types

#include <psapi.h>
#else
#include <sys/resource.h>
#include <unistd.h>
#endif

namespace rt {

namespace {

#ifdef __linux__
// The memory limit of this process's cgroup, or UINT64_MAX.
std::uint64_t cgroup_limit() {
    std::ifstream in("/proc/self/cgroup");
    std::uint64_t best = UINT64_MAX;
    for (std::string line; std::getline(in, line);) {
        // "0::/path" (v2) or "N:memory:/path" (v1; also "N:cpu,memory:/path").
        const auto a = line.find(':'), b = line.find(':', a + 1);
        if (a == std::string::npos || b == std::string::npos) continue;
        const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
        std::vector<std::string> files;
        if (controllers.empty()) {
            files = {"/sys/fs/cgroup" + path + "/memory.max", "/sys/fs/cgroup/memory.max"};
        } else if (("," + controllers + ",").find(",memory,") != std::string::npos) {
            files = {"/sys/fs/cgroup/memory" + path + "/memory.limit_in_bytes",
                     "/sys/fs/cgroup/memory/memory.limit_in_bytes"};
        }
        for (const std::string& f : files) {
            std::ifstream lim(f);
            std::string v;
            if (!(lim >> v)) continue;
            if (v != "max") {
                std::uint64_t n = 0;
                std::istringstream(v) >> n;
                if (n > 0) best = std::min(best, n);
            }
            break;  // the process's own file answers; the root's only stands in when it is missing
        }
    }
    return best;
}

// A field of /proc/self/status in bytes ("VmSize", "VmRSS"), 0 when unknown.
std::uint64_t status_bytes(const std::string& field) {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.compare(0, field.size() + 1, field + ":") == 0) {
            std::uint64_t kb = 0;
            std::istringstream(line.substr(field.size() + 1)) >> kb;
            return kb * 1024;
        }
    return 0;
}
#endif

}  // namespace

MemoryLimit memory_limit() {
    MemoryLimit m;
    // What is left under a limit, given what already counts against it.
    auto consider = [&](std::uint64_t limit, std::uint64_t used, const char* source) {
        const std::uint64_t left = limit > used ? limit - used : 0;
        if (left < m.bytes) m = {left, source};
    };
#ifdef _WIN32
    MEMORYSTATUSEX st{};
    st.dwLength = sizeof st;
    if (GlobalMemoryStatusEx(&st)) {
        consider(st.ullTotalPhys, 0, "of physical memory");
        consider(st.ullAvailVirtual, 0, "of free address space");
    }
#else
#ifdef __linux__
    const std::uint64_t rss = status_bytes("VmRSS");
    // Address space: what is mapped now, and glibc's 64 MB heap reserve for each worker thread.
    const std::uint64_t mapped =
        status_bytes("VmSize") + 64ull * 1024 * 1024 * std::max(1u, std::thread::hardware_concurrency());
#else
    const std::uint64_t rss = 0, mapped = 0;
#endif
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) consider(std::uint64_t(pages) * std::uint64_t(page), rss, "of physical memory");
    rlimit as{};
    if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
        consider(std::uint64_t(as.rlim_cur), mapped, "under its address-space limit (RLIMIT_AS, ulimit -v)");
#ifdef __linux__
    consider(cgroup_limit(), rss, "under its cgroup's memory limit");
#endif
#endif
    return m;
}

std::uint64_t peak_resident_bytes() {
#ifdef __linux__
    return status_bytes("VmHWM");
#elif defined(_WIN32)
    PROCESS_MEMORY_COUNTERS pmc{};
    return GetProcessMemoryInfo(GetCurrentProcess(), &pmc, sizeof pmc) ? std::uint64_t(pmc.PeakWorkingSetSize) : 0;
#else
    return 0;
#endif
}

std::string format_bytes(std::uint64_t bytes) {
    char buf[32];
    if (bytes >= (1ull << 30))
        std::snprintf(buf, sizeof buf, "%.1f GB", double(bytes) / double(1ull << 30));
    else
        std::snprintf(buf, sizeof buf, "%.0f MB", double(bytes) / double(1ull << 20));
    return buf;
}

}  // namespace rt
