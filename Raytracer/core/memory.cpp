#include "memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#ifdef _WIN32
#define NOMINMAX
#include <windows.h>
#include <psapi.h>
#else
#include <sys/resource.h>
#include <unistd.h>
#endif

#include "error.h"

namespace rt {

namespace {

constexpr std::uint64_t fixed_bytes = 64ull << 20;  // program, libraries, threads' stacks, font, window
// Peak bytes per sphere, measured with /usr/bin/time -f %M on the original
// scene at 1 and 4 million spheres (the difference over 3 million): 101 with
// a BVH (12 the sphere set's centre, 24 its entry, the builder's box,
// centroid and index and, at its end, the index in leaf order, the nodes),
// 63 tested directly. Rounded up.
constexpr std::uint64_t bytes_per_tree_object = 104;
constexpr std::uint64_t bytes_per_direct_object = 68;
// A mesh triangle's share of its BVH build at its peak: the builder's box,
// centroid and index, the nodes, the leaf-order index and the packed
// triangle (40). Measured with --stats' peak_rss_kb on a 2,000,000-triangle
// grid: 361 MB in all, load included; the loaded mesh itself (positions,
// indices) is resident already when the estimate is made.
constexpr std::uint64_t bytes_per_triangle = 120;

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
            files = {"/sys/fs/cgroup/memory" + path + "/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.limit_in_bytes"};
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

MemoryEstimate estimate_memory(const Scene& scene, bool window) {
    MemoryEstimate e;
    e.objects = scene.objects().size();
    for (const RandomSpheres& g : scene.random_spheres) e.objects += std::uint64_t(g.count);
    const bool tree = scene.render.structure != Structure::None;  // the settings main() passes to prepare() and render()
    for (const TriangleMesh* m : scene.meshes()) e.triangles += m->triangle_count();
    e.scene = fixed_bytes + e.objects * (tree ? bytes_per_tree_object : bytes_per_direct_object) + e.triangles * bytes_per_triangle;
    e.image = std::uint64_t(scene.render.width) * std::uint64_t(scene.render.height) * (window ? 40 : 32);
    return e;
}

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
    const std::uint64_t mapped = status_bytes("VmSize") + 64ull * 1024 * 1024 * std::max(1u, std::thread::hardware_concurrency());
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
    if (bytes >= (1ull << 30)) std::snprintf(buf, sizeof buf, "%.1f GB", double(bytes) / double(1ull << 30));
    else std::snprintf(buf, sizeof buf, "%.0f MB", double(bytes) / double(1ull << 20));
    return buf;
}

void check_memory(const MemoryEstimate& need, const MemoryLimit& limit, const std::string& source) {
    if (need.total() <= limit.bytes) return;
    throw InputError({source}, "this render needs about " + format_bytes(need.total()) + " (" + std::to_string(need.objects) +
                                   " objects: " + format_bytes(need.scene) + "; image: " + format_bytes(need.image) +
                                   "), more than this process has left: " + format_bytes(limit.bytes) + " " + limit.source +
                                   ". Lower --spheres (about " + std::to_string(bytes_per_tree_object) + " bytes a sphere)" +
                                   (need.triangles > 0 ? ", the meshes' triangles (" + std::to_string(need.triangles) + ", about " +
                                                             std::to_string(bytes_per_triangle) + " bytes each)"
                                                       : std::string()) +
                                   " or --width and --height (32 bytes a pixel)");
}

void check_mesh_memory(std::uint64_t vertices, std::uint64_t normals, std::uint64_t texcoords, std::uint64_t triangles,
                       const MemoryLimit& limit, const std::string& path) {
    // tinyobjloader while it parses: 12 bytes a vertex and a normal, 8 a
    // texture coordinate, and per face a vector of its corners (12 bytes
    // each, with the allocation's own overhead about 90 bytes a triangle)
    // before they are copied out (12 a corner, 12 a face); ours: the lines'
    // numbers, positions, indices and normal sums. Measured: 2,000,000
    // triangles and 1,002,001 vertices peak at 361 MB, build included.
    const std::uint64_t need = vertices * 40 + normals * 28 + texcoords * 8 + triangles * 150;
    if (need <= limit.bytes) return;
    throw InputError({path}, "loading this mesh needs about " + format_bytes(need) + " (" + std::to_string(triangles) +
                                 " triangles, " + std::to_string(vertices) + " vertices), more than this process has left: " +
                                 format_bytes(limit.bytes) + " " + limit.source + ". Use a smaller mesh (fewer triangles)");
}

}  // namespace rt
