#include "slices.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "base/error.h"
#include "io/atomic_file.h"
#include "io/input_file.h"
#include "io/names.h"
#include "scene/memory_estimate.h"

namespace rt::app {

Slice parse_slice(const std::string& text) {
    Slice s;
    char slash = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &s.k, &slash, &s.n, &extra) != 3 || slash != '/' || s.n < 1 || s.k < 1 ||
        s.k > s.n)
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
    out << "raytracer slice\nscene " << std::hex << i.scene << std::dec << "\nslice " << i.k << " " << i.n
        << "\nsamples " << i.first << " " << i.last << " " << i.spp << "\nsize " << i.width << " " << i.height
        << "\ntone " << i.white << " " << i.gamma << "\npixels " << std::hex << i.pixels << std::dec << "\n";
    return out.str();
}

// The FNV-1a hash of an image's floats in the order the PFM stores them
// (bottom row first, little-endian): the sidecar's "pixels" line, so a PFM
// and a sidecar from two runs that wrote one output at once cannot pass for a pair.
std::uint64_t pixels_hash(const Image& img) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (int y = img.height - 1; y >= 0; --y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const std::uint32_t u = std::bit_cast<std::uint32_t>(img.at(x, y)[c]);
                for (int b = 0; b < 32; b += 8) h = (h ^ ((u >> b) & 0xffu)) * 0x100000001b3ull;
            }
    return h;
}

SliceInfo read_sidecar(const std::string& pfm, const std::atomic<bool>* cancel) {
    const std::string path = pfm + ".slice";
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError({path}, "no sidecar (is " + pfm + " a --slice output?)");
    InputFile file(path, "the slice's sidecar", cancel);
    if (file.size() > 4096) throw InputError({path}, "not a raytracer slice sidecar (over 4 KB)");
    std::istream in(&file);
    std::vector<std::string> text;
    for (std::string line; std::getline(in, line);) text.push_back(line);
    file.check();
    if (text.empty() || text[0] != "raytracer slice") throw InputError({path, 1, 1}, "not a raytracer slice sidecar");
    std::map<std::string, std::string> lines;
    for (std::size_t n = 1; n < text.size(); ++n) {
        const auto sp = text[n].find(' ');
        if (sp == std::string::npos) throw InputError({path, int(n) + 1, 1}, "expected 'key values'");
        lines[text[n].substr(0, sp)] = text[n].substr(sp + 1);
    }
    SliceInfo i;
    auto field = [&](const char* key) -> std::istringstream {
        const auto it = lines.find(key);
        if (it == lines.end()) throw InputError({path}, std::string("no '") + key + "' line");
        return std::istringstream(it->second);
    };
    auto ended = [](std::istringstream& f) { return !f.fail() && (f.eof() || (f >> std::ws).eof()); };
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
    std::istringstream px = field("pixels");
    px >> std::hex >> i.pixels;
    int first = 0, last = 0;
    if (ended(k) && i.n >= 1 && i.k >= 1 && i.k <= i.n && i.spp >= 1) slice_range(i.spp, {i.k, i.n}, first, last);
    // What a --slice run can write: sizes and counts the options allow, the
    // sample range its slice number gives, a tone map the loader accepts.
    if (!ended(s) || !ended(k) || !ended(smp) || !ended(sz) || !ended(t) || !ended(px) || i.n < 1 || i.k < 1 ||
        i.k > i.n || i.width < 1 || i.height < 1 || i.width > 16384 || i.height > 16384 || i.spp < 1 ||
        i.spp > 1 << 20 || i.first != first || i.last != last || !std::isfinite(i.white) || !(i.white > 0.0f) ||
        !std::isfinite(i.gamma) || !(i.gamma > 0.0f))
        throw InputError({path}, "malformed slice sidecar");
    return i;
}

}  // namespace

std::uint64_t scene_hash(const std::string& scene_path, const Scene& scene, const SceneSettings& settings) {
    std::ifstream in(scene_path, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const SceneSettings& r = settings;
    const CameraSettings& c = scene.camera;
    std::ostringstream s;
    s.precision(9);
    s << r.width << ' ' << r.height << ' ' << r.spp << ' ' << r.max_depth << ' ' << r.seed << ' ' << name(r.sampler)
      << ' ' << r.light_samples << ' ' << name(r.light_strategy) << ' ' << r.min_weight << ' ' << r.transmissive_shadows
      << ' ' << r.noise << ' ' << name(c.projection) << ' ' << c.position.x << ' ' << c.position.y << ' '
      << c.position.z << ' ' << c.look_at.x << ' ' << c.look_at.y << ' ' << c.look_at.z << ' ' << c.up.x << ' '
      << c.up.y << ' ' << c.up.z << ' ' << c.fov << ' ' << c.view_height << ' ' << name(r.integrator) << ' '
      << r.max_bounces << ' ' << r.roulette_from << ' ' << r.clamp << ' ' << r.noise_floor << ' ' << r.flush_denormals
      << ' ' << r.white << ' ' << r.gamma << ' ' << c.aperture << ' ' << c.focus_distance;
    for (const RandomSpheres& g : scene.random_spheres) s << ' ' << g.count;
    std::uint64_t h = fnv1a(fnv1a(0xcbf29ce484222325ull, file), s.str());
    // The meshes', textures' and environment's files too: one edited
    // between slices changes the pixels while the scene file stays the same.
    auto add_file = [&](const std::string& path) {
        std::ifstream f(path, std::ios::binary);
        h = fnv1a(h, path);
        h = fnv1a(h, std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>()));
    };
    for (const TriangleMesh* m : scene.meshes()) {
        add_file(m->path);
        for (const std::string& f : m->material_files) add_file(f);
    }
    for (const Texture& t : scene.textures)
        if (t.image) add_file(t.image->path);
    if (scene.environment) add_file(scene.environment->image().path);
    return h;
}

void write_slice(const std::string& path, const Image& sums, SliceInfo info, const std::atomic<bool>* cancel) {
    info.pixels = pixels_hash(sums);
    write_image(path, sums, {info.white, info.gamma}, cancel);
    const std::string text = sidecar_text(info);
    AtomicFile f(path + ".slice", cancel);
    f.write(text.data(), text.size());
    f.commit();
}

SliceInfo merge_slices(const std::vector<std::string>& inputs, const std::string& output,
                       const std::atomic<bool>* cancel, ExrPixel exr) {
    if (inputs.empty()) throw InputError({"<command line>"}, "--merge: no slices given");
    std::error_code ec;
    for (const std::string& p : inputs)
        for (const std::string& f : {p, p + ".slice"})
            if (std::filesystem::equivalent(output, f, ec))
                throw InputError({output}, "is " + f + ", one of the files being merged; choose another output name");
    std::vector<std::pair<SliceInfo, std::string>> slices;
    for (const std::string& p : inputs) slices.emplace_back(read_sidecar(p, cancel), p);
    std::sort(slices.begin(), slices.end(), [](const auto& a, const auto& b) { return a.first.k < b.first.k; });
    const SliceInfo& first = slices.front().first;
    for (std::size_t j = 0; j < slices.size(); ++j) {
        const SliceInfo& i = slices[j].first;
        const std::string& p = slices[j].second;
        if (i.scene != first.scene || i.n != first.n || i.spp != first.spp || i.width != first.width ||
            i.height != first.height || i.white != first.white || i.gamma != first.gamma)
            throw InputError({p}, "belongs to another render than " + slices.front().second +
                                      " (another scene, settings, size or slice count)");
        if (j > 0 && i.k == slices[j - 1].first.k)
            throw InputError({p}, "slice " + std::to_string(i.k) + " is given twice");
    }
    if (int(slices.size()) != first.n) {
        std::string missing;
        for (int k = 1, j = 0; k <= first.n; ++k) {
            if (j < int(slices.size()) && slices[std::size_t(j)].first.k == k)
                ++j;
            else
                missing += (missing.empty() ? "" : ", ") + std::to_string(k);
        }
        throw InputError({"<command line>"},
                         "--merge: missing slice(s) " + missing + " (of " + std::to_string(first.n) + ")");
    }
    // The sum and one slice at a time, with the PNG's bytes: checked before allocating.
    const std::uint64_t pixels = std::uint64_t(first.width) * std::uint64_t(first.height);
    MemoryEstimate need;
    need.image = pixels * 28;
    need.scene = 64ull << 20;
    check_memory(need, memory_limit(), slices.front().second + ".slice");
    Image total(first.width, first.height);
    for (const auto& [info, p] : slices) {
        const Image part = read_linear_image(p, cancel, pixels * 12);
        if (part.width != first.width || part.height != first.height)
            throw InputError({p}, "its image is not the size its sidecar names");
        if (pixels_hash(part) != info.pixels)
            throw InputError({p},
                             "its pixels are not the ones its sidecar describes (was it rewritten, or written by two "
                             "runs at once?)");
        for (std::size_t i = 0; i < total.pixels.size(); ++i) {
            const glm::vec3 v = part.pixels[i];
            // Sums of radiance: finite and not negative, or the file is not a render's.
            if (!(v.x >= 0.0f && v.y >= 0.0f && v.z >= 0.0f) || !std::isfinite(v.x + v.y + v.z))
                throw InputError({p}, "pixel (" + std::to_string(i % std::size_t(first.width)) + ", " +
                                          std::to_string(i / std::size_t(first.width)) +
                                          ") holds a negative, infinite or NaN sum");
            total.pixels[i] += v;
        }
        if (cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
    }
    for (glm::vec3& v : total.pixels) v /= float(first.spp);
    write_image(output, total, {first.white, first.gamma}, cancel, 0, exr);
    return first;
}

}  // namespace rt::app
