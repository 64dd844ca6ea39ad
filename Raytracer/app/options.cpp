#include "options.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "report.h"

#include "base/error.h"
#include "base/nearest.h"
#include "io/image_file.h"
#include "io/setting_table.h"

namespace rt::app {

namespace fs = std::filesystem;

namespace {

// CLI11's own range validator prints the type's whole range for open bounds;
// this one says exactly what is allowed.
CLI::Validator in_range(long long lo, long long hi) {
    return CLI::Validator(
        [lo, hi](std::string& s) -> std::string {
            long long v = 0;
            std::istringstream in(s);
            if (!(in >> v) || !in.eof()) {
                // All digits yet unreadable: too large for any integer we take.
                const bool digits = !s.empty() &&
                                    s.find_first_not_of("0123456789", s[0] == '-' ? 1 : 0) == std::string::npos &&
                                    s != "-";
                if (digits) return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not " + s;
                return "must be an integer, not '" + s + "'";
            }
            if (v < lo || v > hi)
                return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not " + s;
            return {};
        },
        "[" + std::to_string(lo) + ".." + std::to_string(hi) + "]");
}

// A real row's range; unlike CLI11's Range, NaN is refused (every comparison
// with it is false).
CLI::Validator real_in(const RealSetting& row) {
    const std::string range = range_text(row);
    return CLI::Validator(
        [&row, range](std::string& s) -> std::string {
            char* end = nullptr;
            const float v = std::strtof(s.c_str(), &end);
            if (s.empty() || end != s.c_str() + s.size() || !admits(row, v))
                return "must be a number in " + range + ", not " + s;
            return {};
        },
        range);
}

// The message for arguments CLI11 could not place: the first unknown option
// by name, with the nearest known one (or the word a newcomer means by it).
std::string unexpected(const CLI::App& cli) {
    const std::vector<std::string> extras = cli.remaining();
    std::string bad;
    for (const std::string& e : extras)
        if (e.size() > 1 && e[0] == '-') {
            bad = e.substr(0, e.find('='));
            break;
        }
    if (bad.empty())
        return "unexpected argument '" + (extras.empty() ? std::string() : extras[0]) + "' (one scene at most)";
    static const std::pair<const char*, const char*> meant[] = {{"--samples", "--spp"},
                                                                {"--samples-per-pixel", "--spp"},
                                                                {"--out", "--output"},
                                                                {"--scene", "SCENE (no option name)"},
                                                                {"--builder", "--bvh"},
                                                                {"--fov", "fov in the scene's [camera]"},
                                                                {"--size", "--width and --height"}};
    for (const auto& [word, option] : meant)
        if (bad == word) return bad + ": unknown option; did you mean " + option + "?";
    std::string best;
    std::size_t best_d = SIZE_MAX;
    for (const CLI::Option* opt : cli.get_options())
        for (const std::string& n : opt->get_lnames()) {
            const std::size_t d = edit_distance(bad, "--" + n);
            if (d < best_d) {
                best_d = d;
                best = "--" + n;
            }
        }
    if (!best.empty() && best_d <= 3) return bad + ": unknown option; did you mean " + best + "?";
    return bad + ": unknown option (raytracer --help lists them)";
}

}  // namespace

std::string version_text() {
    return std::string("raytracer ") + RT_VERSION + " (commit " + RT_COMMIT + "), built " + RT_BUILD_TYPE + " with " +
#if defined(__clang__)
           "clang " + __clang_version__ +
#elif defined(__GNUC__)
           "GCC " + __VERSION__ +
#elif defined(_MSC_VER)
           "MSVC " + std::to_string(_MSC_VER) +
#else
           std::string("an unknown compiler") +
#endif
           ", flags: " + RT_BUILD_FLAGS + (RT_STATS ? ", counters on" : ", counters off (RT_STATS=OFF)") +
           "\ninstruction set " + isa_text() + "; this binary holds " + RT_ISA_LIST;
}

Options parse_options(int argc, const char* const* argv) {
    Options o;
    std::string integrator;
    CLI::App cli{
        "raytracer: a small raytracer, Whitted-style or path tracing.\n"
        "Renders SCENE (a TOML file in scenes/, default scenes/default.toml); options override the file."};
    // Whether the file can be written is checked after the scene is read (check_writable).
    const CLI::Validator image_file(
        [](std::string& s) -> std::string {
            const std::string file = fs::path(s).filename().string();
            if (file.empty() || file == "." || file == "..") return "names a folder, not a file: '" + s + "'";
            if (!supported_image_extension(s)) {
                if (supported_image_extension("x" + file))  // ".png": a dot file, no extension
                    return "'" + file + "' is an extension without a name; give the file a name, like image" + file;
                if (fs::path(s).extension() == ".exr" && !exr_supported())
                    return std::string("'") + s + "': " + no_exr_message;
                return "must end in .png, .pfm or .exr, not '" + s + "'";
            }
            return {};
        },
        "FILE");
    cli.add_option("scene", o.scene, "scene file, or the name of one in scenes/ (default: default)");
    // The numbers: io/setting_table.h's rows, their ranges shared with the loader.
    o.integers.resize(integer_settings().size());
    o.reals.resize(real_settings().size());
    for (std::size_t i = 0; i < integer_settings().size(); ++i)
        if (const IntegerSetting& row = integer_settings()[i]; row.flag)
            cli.add_option(row.flag, o.integers[i], row.help)->check(in_range(row.min, row.max));
    for (std::size_t i = 0; i < real_settings().size(); ++i)
        if (const RealSetting& row = real_settings()[i]; row.flag)
            cli.add_option(row.flag, o.reals[i], row.help)->check(real_in(row));
    cli.add_option("--integrator", integrator,
                   "light transport: whitted (direct light, mirrors and glass; the default) or path (path tracing: "
                   "light bounces off diffuse surfaces too)")
        ->check(CLI::IsMember(all_names<IntegratorKind>()));
    cli.add_option("--spheres", o.spheres, "count of the scene's random spheres")
        ->check(in_range(0, max_random_spheres));
    std::string camera, structure, builder, strategy, sampler;
    cli.add_option("--camera", camera, "camera model")->check(CLI::IsMember(all_names<Projection>()));
    cli.add_option(
           "--structure", structure,
           "acceleration structure: none (every ray tests every object), bvh (one BVH over every bounded "
           "object), mix (a BVH without the huge and unbounded objects; the default, fastest on the shipped scenes)")
        ->check(CLI::IsMember(all_names<Structure>()));
    cli.add_option("--bvh", builder,
                   "BVH builder: median (the original's split) or sah (binned SAH; the default, faster)")
        ->check(CLI::IsMember(all_names<BvhBuilder>()));
    cli.add_option("--light-strategy", strategy,
                   "area-light sampling: area (uniform over the light) or solid-angle (uniform over the solid angle it "
                   "subtends; the default, less noise for large and near lights)")
        ->check(CLI::IsMember(all_names<LightStrategy>()));
    cli.add_option("--sampler", sampler,
                   "how samples are placed in the pixel and on area lights: random (independent), stratified "
                   "(jittered grid), cmj (correlated multi-jittered; the default) or sobol (Owen-scrambled Sobol'); "
                   "random and sobol are progressive")
        ->check(CLI::IsMember(all_names<SamplerKind>()));
    cli.add_option("--samples-map", o.samples_map,
                   "with --noise: also write a PNG heat map of the samples each pixel took")
        ->check(image_file);
    cli.add_option("--slice", o.slice,
                   "K/N: render only the K-th of N ranges of the samples per pixel, to a .pfm of linear sums with a "
                   "sidecar OUTPUT.slice; join them with --merge (headless)");
    cli.add_option("--merge", o.merge,
                   "join the --slice outputs of one render (all N of them) into --output, then exit");
    cli.add_option("--output,-o", o.output,
                   "output image: .png (tone-mapped), .pfm (linear float) or .exr (OpenEXR, linear; --exr-type)")
        ->check(image_file);
    std::string exr_type = "float";
    cli.add_option("--exr-type", exr_type,
                   "how an .exr --output stores each channel: float (32 bits, every bit kept; the default) or half "
                   "(16 bits, the nearest half)")
        ->check(CLI::IsMember({"float", "half"}));
    cli.add_flag("--headless", o.headless, "render to a file, open no window");
    cli.add_flag(
        "--exit-when-done", o.exit_when_done,
        "window: close it and exit once the last pass is shown; with --output, save the render there (as headless)");
    std::string isa;  // read by app/isa_main.cpp before this copy started; named here for --help and its check
    cli.add_option("--isa", isa,
                   std::string("instruction set of the copy to run (default: the widest this CPU runs; also RT_ISA); "
                               "this binary holds ") +
                       RT_ISA_LIST)
        ->check(CLI::IsMember({"sse2", "avx2", "avx512"}));
    cli.add_flag("--stats", o.stats, "print ray counts, box and object tests, and times");
    cli.add_flag("--explain", o.explain,
                 "with --time or --error: print every method weighed, with its measured noise, bias and cost");
    bool version = false;
    cli.add_flag("--version", version, "print the version, commit, compiler and build flags");
    cli.footer(
        "Without --output the image goes to SCENE.png in the working directory (S in the window: SCENE-window.png).\n"
        "Window keys: S save the render, P print the view's [camera], R restart, C reset the camera, O "
        "orthographic/perspective,\n"
        "B next structure, I Whitted/path tracing, + / - double/halve the samples, ] / [ double/halve the light "
        "samples,\n"
        "drag orbit, wheel zoom, H help, Esc quit.");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << cli.help();
        o.help = true;
        return o;
    } catch (const CLI::ExtrasError&) {
        throw InputError({"<command line>"}, unexpected(cli));
    } catch (const CLI::ParseError& e) {
        throw InputError({"<command line>"}, e.what());
    }
    if (version) {
        std::cout << version_text() << '\n';
        o.help = true;  // printed; nothing to render
        return o;
    }
    o.exr = exr_type == "half" ? ExrPixel::Half : ExrPixel::Float;
    // The validators above admit only the table's names.
    if (!camera.empty()) o.camera = from_name<Projection>(camera);
    if (!structure.empty()) o.structure = from_name<Structure>(structure);
    if (!builder.empty()) o.builder = from_name<BvhBuilder>(builder);
    if (!strategy.empty()) o.light_strategy = from_name<LightStrategy>(strategy);
    if (!sampler.empty()) o.sampler = from_name<SamplerKind>(sampler);
    if (!integrator.empty()) o.integrator = from_name<IntegratorKind>(integrator);
    return o;
}

void apply_options(const Options& o, SceneFile& file) {
    Scene& scene = file.scene;
    SceneSettings& r = file.render;
    for (std::size_t i = 0; i < o.integers.size(); ++i)
        if (o.integers[i]) integer_settings()[i].set(r, *o.integers[i]);
    for (std::size_t i = 0; i < o.reals.size(); ++i)
        if (o.reals[i]) real_settings()[i].set(r, *o.reals[i]);
    if (o.integrator) r.integrator = *o.integrator;
    if (o.structure) r.structure = *o.structure;
    if (o.builder) r.bvh.builder = *o.builder;
    if (o.light_strategy) r.light_strategy = *o.light_strategy;
    if (o.sampler) r.sampler = *o.sampler;
    if (r.time > 0.0f || r.error > 0.0f) {
        // The budget chooses these; the scene file's own are only where it starts.
        const char* budget = r.time > 0.0f ? "--time" : "--error";
        if (r.time > 0.0f && r.error > 0.0f)
            throw InputError({"<command line>"}, "--time and --error: give a time budget or an error target, not both");
        auto given = [&](const char* key) {
            for (std::size_t i = 0; i < o.integers.size(); ++i)
                if (o.integers[i] && integer_settings()[i].key && std::string(integer_settings()[i].key) == key)
                    return true;
            for (std::size_t i = 0; i < o.reals.size(); ++i)
                if (o.reals[i] && real_settings()[i].key && std::string(real_settings()[i].key) == key) return true;
            return false;
        };
        const std::pair<bool, const char*> chosen[] = {
            {o.integrator.has_value(), "--integrator"},  {given("spp"), "--spp"},
            {given("light_samples"), "--light-samples"}, {o.light_strategy.has_value(), "--light-strategy"},
            {o.sampler.has_value(), "--sampler"},        {given("noise"), "--noise"}};
        for (const auto& [set, flag] : chosen)
            if (set)
                throw InputError({"<command line>"}, std::string(flag) + " with " + budget + ": " + budget +
                                                         " chooses the method and the samples itself; drop " + flag +
                                                         " or " + budget);
    } else if (o.explain) {
        throw InputError({"<command line>"}, "--explain: only --time or --error weighs methods to explain");
    }
    if (const std::string conflict = settings_conflict(r); !conflict.empty())
        throw InputError({"<command line>"}, "--noise: " + conflict + "; add --sampler sobol (or random)");
    if (!o.samples_map.empty() && !(r.noise > 0.0f))
        throw InputError({"<command line>"},
                         "--samples-map: only adaptive sampling (--noise) varies the samples per pixel");
    if (o.camera) scene.camera.projection = *o.camera;
    if (o.spheres) {
        if (scene.random_spheres.empty())
            throw InputError({"<command line>"}, "--spheres: the scene has no [[random_spheres]] entry to size");
        const std::int64_t total = std::int64_t(*o.spheres) * std::int64_t(scene.random_spheres.size());
        if (total > max_random_spheres)
            throw InputError({"<command line>"},
                             "--spheres: the scene has " + std::to_string(scene.random_spheres.size()) +
                                 " [[random_spheres]] entries, each would make " + std::to_string(*o.spheres) +
                                 ": more than " + std::to_string(max_random_spheres) + " in all");
        for (RandomSpheres& g : scene.random_spheres) g.count = *o.spheres;
    }
}

std::string resolve_scene(const std::string& name, const std::string& argv0) {
    const std::string wanted = name.empty() ? "default" : name;
    std::vector<fs::path> candidates{wanted, wanted + ".toml"};
    // Bare names also resolve against the shipped scenes, wherever we run from.
    if (fs::path(wanted).parent_path().empty()) {
        std::error_code ec;
        fs::path exe = fs::canonical("/proc/self/exe", ec);
        if (ec) exe = fs::absolute(argv0, ec);
        std::vector<fs::path> roots{fs::current_path(ec)};
        for (fs::path d = exe.parent_path(); !d.empty() && d != d.root_path(); d = d.parent_path()) roots.push_back(d);
        roots.push_back(exe.parent_path().parent_path() / "share" / "raytracer");
#ifdef RT_SOURCE_SCENES
        roots.push_back(fs::path(RT_SOURCE_SCENES).parent_path());  // a build tree outside the sources
#endif
        for (const fs::path& root : roots) {
            candidates.push_back(root / "scenes" / wanted);
            candidates.push_back(root / "scenes" / (wanted + ".toml"));
        }
    }
    // A candidate that exists but cannot be a scene (a folder, a FIFO, a
    // symlink loop) is reported as such when no other candidate is a file.
    std::string problem;
    for (const fs::path& c : candidates) {
        std::error_code ec;
        const fs::file_status st = fs::status(c, ec);
        if (fs::is_regular_file(st)) return c.string();
        if (!problem.empty()) continue;
        if (ec && ec != std::errc::no_such_file_or_directory)
            problem = c.string() + ": " + ec.message();
        else if (fs::is_directory(st))
            problem = c.string() + " is a folder, not a scene file";
        else if (fs::exists(st))
            problem = c.string() + " is not a regular file (a FIFO, socket or device)";
    }
    if (!problem.empty()) throw InputError({wanted}, "cannot read the scene: " + problem);
    // The shipped scenes it could have meant: the nearest name, else all of them.
    std::vector<std::string> known;
    for (const fs::path& c : candidates) {
        std::error_code ec;
        if (c.parent_path().filename() != "scenes" || !fs::is_directory(c.parent_path(), ec)) continue;
        for (const auto& e : fs::directory_iterator(c.parent_path(), ec))
            if (e.path().extension() == ".toml" &&
                std::find(known.begin(), known.end(), e.path().stem().string()) == known.end())
                known.push_back(e.path().stem().string());
    }
    std::sort(known.begin(), known.end());
    std::string hint;
    if (const std::string near = nearest(fs::path(wanted).stem().string(), known); !near.empty())
        hint = "; did you mean " + near + "?";
    else if (!known.empty()) {
        hint = "; the scenes shipped with it are";
        for (std::size_t i = 0; i < known.size(); ++i) hint += (i == 0 ? " " : ", ") + known[i];
    }
    throw InputError({wanted},
                     "no such scene file" + hint +
                         " (looked for it as given, with .toml, and in the scenes/ folders near the program)");
}

}  // namespace rt::app
