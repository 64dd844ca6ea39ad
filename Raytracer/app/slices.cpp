#include "slices.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "atomic_file.h"
#include "error.h"
#include "names.h"

namespace rt::app {

Slice parse_slice(const std::string& text) {
    Slice s;
    char slash = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &s.k, &slash, &s.n, &extra) != 3 || slash != '/' || s.n < 1 || s.k < 1 || s.k > s.n)
        throw InputError({"<command line>"}, "--slice: '" + text + "' is not K/N with 1 <= K <= N (as 2/4)");
    return s;
}

void slice_range(int spp, Slice s, int& first, int& last) {
    first = int(std::int64_t(s.k - 1) * spp / s.n);
    last = int(std::int64_t(s.k) * spp / s.n);
}

namespace {

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
    for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

std::string sidecar_text(const SliceInfo& i) {
    std::ostringstream out;
    out << "raytracer slice\nscene " << std::hex << i.scene << std::dec << "\nslice " << i.k << " " << i.n << "\nsamples "
        << i.first << " " << i.last << " " << i.spp << "\nsize " << i.width << " " << i.height << "\ntone " << i.white << " "
        << i.gamma << "\n";
    return out.str();
}

SliceInfo read_sidecar(const std::string& pfm) {
    const std::string path = pfm + ".slice";
    std::ifstream in(path);
    if (!in) throw InputError({path}, "cannot read the slice's sidecar (is " + pfm + " a --slice output?)");
    std::map<std::string, std::string> lines;
    std::string line;
    std::getline(in, line);
    if (line != "raytracer slice") throw InputError({path, 1, 1}, "not a raytracer slice sidecar");
    for (int n = 2; std::getline(in, line); ++n) {
        const auto sp = line.find(' ');
        if (sp == std::string::npos) throw InputError({path, n, 1}, "expected 'key values'");
        lines[line.substr(0, sp)] = line.substr(sp + 1);
    }
    SliceInfo i;
    auto field = [&](const char* key) -> std::istringstream {
        const auto it = lines.find(key);
        if (it == lines.end()) throw InputError({path}, std::string("no '") + key + "' line");
        return std::istringstream(it->second);
    };
    std::istringstream s = field("scene");
    s >> std::hex >> i.scene;
    std::istringstream k = field("slice");
    k >> i.k >> i.n;
    std::istringstream smp = field("samples");
    smp >> i.first >> i.last >> i.spp;
    std::istringstream sz = field("size");
    sz >> i.width >> i.height;
    std::istringstream t = field("tone");
    t >> i.white >> i.gamma;
    if (!s || !k || !smp || !sz || !t || i.n < 1 || i.k < 1 || i.k > i.n || i.width < 1 || i.height < 1 || i.first < 0 ||
        i.last < i.first || i.last > i.spp)
        throw InputError({path}, "malformed slice sidecar");
    return i;
}

}  // namespace

std::uint64_t scene_hash(const std::string& scene_path, const Scene& scene) {
    std::ifstream in(scene_path, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const RenderSettings& r = scene.render;
    const CameraSettings& c = scene.camera;
    std::ostringstream s;
    s.precision(9);
    s << r.width << ' ' << r.height << ' ' << r.spp << ' ' << r.max_depth << ' ' << r.seed << ' ' << name(r.sampler) << ' '
      << r.light_samples << ' ' << name(r.light_strategy) << ' ' << r.min_weight << ' ' << r.transmissive_shadows << ' '
      << r.noise << ' ' << name(c.projection) << ' ' << c.position.x << ' ' << c.position.y << ' ' << c.position.z << ' '
      << c.look_at.x << ' ' << c.look_at.y << ' ' << c.look_at.z << ' ' << c.up.x << ' ' << c.up.y << ' ' << c.up.z << ' '
      << c.fov << ' ' << c.view_height;
    for (const RandomSpheres& g : scene.random_spheres) s << ' ' << g.count;
    return fnv1a(fnv1a(0xcbf29ce484222325ull, file), s.str());
}

void write_slice(const std::string& path, const Image& sums, const SliceInfo& info) {
    write_image(path, sums, {info.white, info.gamma});
    const std::string text = sidecar_text(info);
    AtomicFile f(path + ".slice");
    f.write(text.data(), text.size());
    f.commit();
}

SliceInfo merge_slices(const std::vector<std::string>& inputs, const std::string& output) {
    if (inputs.empty()) throw InputError({"<command line>"}, "--merge: no slices given");
    std::vector<std::pair<SliceInfo, std::string>> slices;
    for (const std::string& p : inputs) slices.emplace_back(read_sidecar(p), p);
    std::sort(slices.begin(), slices.end(), [](const auto& a, const auto& b) { return a.first.k < b.first.k; });
    const SliceInfo& first = slices.front().first;
    for (std::size_t j = 0; j < slices.size(); ++j) {
        const SliceInfo& i = slices[j].first;
        const std::string& p = slices[j].second;
        if (i.scene != first.scene || i.n != first.n || i.spp != first.spp || i.width != first.width || i.height != first.height)
            throw InputError({p}, "belongs to another render than " + slices.front().second +
                                      " (another scene, settings, size or slice count)");
        if (j > 0 && i.k == slices[j - 1].first.k) throw InputError({p}, "slice " + std::to_string(i.k) + " is given twice");
    }
    if (int(slices.size()) != first.n) {
        std::string missing;
        for (int k = 1, j = 0; k <= first.n; ++k) {
            if (j < int(slices.size()) && slices[std::size_t(j)].first.k == k) ++j;
            else missing += (missing.empty() ? "" : ", ") + std::to_string(k);
        }
        throw InputError({"<command line>"}, "--merge: missing slice(s) " + missing + " (of " + std::to_string(first.n) + ")");
    }
    Image total(first.width, first.height);
    for (const auto& [info, p] : slices) {
        const Image part = read_pfm(p);
        if (part.width != first.width || part.height != first.height)
            throw InputError({p}, "its image is not the size its sidecar names");
        for (std::size_t i = 0; i < total.pixels.size(); ++i) total.pixels[i] += part.pixels[i];
    }
    for (glm::vec3& v : total.pixels) v /= float(first.spp);
    write_image(output, total, {first.white, first.gamma});
    return first;
}

}  // namespace rt::app
