// raytracer: loads a scene, applies the command line, renders, writes the image.
// Every input error surfaces here as an InputError and becomes exit status 1.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#ifdef _WIN32
#include <io.h>
#else
#include <unistd.h>
#endif

#include "base/error.h"
#include "base/parallel.h"
#include "io/atomic_file.h"
#include "io/scene_loader.h"
#include "options.h"
#include "render/adaptive.h"
#include "render/budget.h"
#include "render/progressive.h"
#include "render/render.h"
#include "report.h"
#include "scene/memory_estimate.h"
#include "scene_text.h"
#include "signals.h"
#include "slices.h"
#if RT_WINDOW
#include "window.h"
#endif

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Progress on stderr: on a terminal one line rewritten in place (\r) at most
// 4 times a second; into a file or pipe (a CI log) whole lines, the first
// after a second and then every 5 seconds, never \r.
bool stderr_is_terminal() {
#ifdef _WIN32
    return _isatty(_fileno(stderr)) != 0;
#else
    return isatty(fileno(stderr)) != 0;
#endif
}

// Whether a progress report is due: first after 1 s, then every `every`.
bool report_due(Clock::time_point start, Clock::time_point& last, Clock::time_point now, bool terminal) {
    if (now - start < std::chrono::seconds(1)) return false;
    const auto every = terminal ? std::chrono::milliseconds(250) : std::chrono::milliseconds(5000);
    if (last != start && now - last < every) return false;
    last = now;
    return true;
}

// A progress line for renders longer than a second. Runs on worker threads;
// try_lock keeps them from queueing on it.
class Progress {
public:
    // deadline, open_ended: progress_figures's (a budget's render).
    explicit Progress(int tiles, double deadline = 0.0, bool open_ended = false)
        : tiles_(tiles), deadline_(deadline), open_ended_(open_ended), start_(Clock::now()), last_(start_) {}
    void tile_done() {
        const int done = ++done_;
        std::unique_lock lock(mutex_, std::try_to_lock);
        if (!lock) return;
        const auto now = Clock::now();
        if (!report_due(start_, last_, now, terminal_) && !(terminal_ && shown_ && done == tiles_)) return;
        shown_ = true;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        const rt::app::ProgressFigures f = rt::app::progress_figures(done, tiles_, elapsed, deadline_, open_ended_);
        std::fprintf(stderr,
                     terminal_ ? "\rrendering %3d%%  %6.1f s elapsed, about %6.1f s left "
                               : "rendering %d%%, %.1f s elapsed, about %.1f s left\n",
                     int(100.0 * f.share), elapsed, f.left);
        std::fflush(stderr);
    }
    void finish() {
        if (shown_ && terminal_) std::fprintf(stderr, "\n");
    }

private:
    const int tiles_;
    const double deadline_;
    const bool open_ended_;
    const bool terminal_ = stderr_is_terminal();
    std::atomic<int> done_{0};
    std::mutex mutex_;
    Clock::time_point start_, last_;
    bool shown_ = false;
};

// Long preparation (millions of spheres): a line on stderr past the first
// second, and the signal flag checked on every report.
// rewritten turns true once a \r line was printed (it then needs its newline).
// Valid while rewritten lives: prepare() calls it, and returns, before that.
rt::ProgressFn prepare_progress(bool& rewritten) {
    const auto start = Clock::now();
    const bool terminal = stderr_is_terminal();
    return [start, last = start, terminal, &rewritten](const char* stage, double fraction) mutable {
        if (rt::app::cancel_flag()) throw rt::Cancelled();
        if (!report_due(start, last, Clock::now(), terminal)) return;
        rewritten = terminal;
        std::fprintf(stderr,
                     terminal ? "\rpreparing: %s %3.0f%%  %6.1f s elapsed " : "preparing: %s %.0f%%, %.1f s elapsed\n",
                     stage, 100.0 * fraction, std::chrono::duration<double>(Clock::now() - start).count());
        std::fflush(stderr);
    };
}

// The output must not be the scene file, and must be writable before we
// spend the render's time on it.
void check_output(const std::string& output, const std::string& scene_path) {
    std::error_code ec;
    if (std::filesystem::equivalent(output, scene_path, ec))
        throw rt::InputError({output}, "is the scene file itself; choose another output name");
    rt::check_writable(output);
}

// The scene being rendered, for the messages of errors caught at the edge.
std::string current_scene;

// --merge: joins the slices into --output.
int merge(const rt::app::Options& o) {
    if (o.output.empty())
        throw rt::InputError({"<command line>"}, "--merge: give the merged image's --output (.png or .pfm)");
    check_output(o.output, "");
    const rt::app::SliceInfo info = rt::app::merge_slices(o.merge, o.output, &rt::app::cancel_flag(), o.exr);
    std::error_code ec;
    std::cout << "merged " << info.n << " slices (" << info.spp << " spp) into "
              << std::filesystem::absolute(o.output, ec).string() << '\n';
    return 0;
}

// What a scene that loads may still get wrong: the loader's warnings (an
// .mtl statement not read), no light (an environment map is one), lights
// that face nothing, meshes whose faces were dropped. Warnings on stderr.
void warn_about(const rt::SceneFile& file, const std::string& scene_path) {
    const rt::Scene& scene = file.scene;
    for (const rt::Warning& w : file.warnings) std::cerr << w.text() << '\n';
    if (scene.point_lights.empty() && scene.area_lights.empty() && !scene.environment)
        std::cerr << scene_path << ": warning: the scene has no [[light]], so every diffuse surface renders black\n";
    for (const std::string& w : rt::app::lights_facing_nothing(scene))
        std::cerr << scene_path << ": warning: " << w << '\n';
    for (const rt::TriangleMesh* m : scene.meshes()) {
        if (m->degenerate > 0)
            std::cerr << m->path << ": warning: " << m->degenerate << " triangle" << (m->degenerate == 1 ? "" : "s")
                      << " of zero area (a float cross product of exactly 0) dropped\n";
        if (m->untriangulated > 0)
            std::cerr << m->path << ": warning: the polygons' triangulation (tinyobjloader's ear clipping) left out "
                      << m->untriangulated
                      << " of their triangles (n - 2 for n vertices): self-intersecting or folded polygons?\n";
    }
}

// --slice K/N, checked against the settings (empty n: no slice).
rt::app::Slice slice_of(const rt::app::Options& o, const rt::SceneSettings& settings) {
    rt::app::Slice slice;
    if (o.slice.empty()) return slice;
    slice = rt::app::parse_slice(o.slice);
    if (settings.noise > 0.0f)
        throw rt::InputError({"<command line>"},
                             "--slice: adaptive sampling (--noise) cannot be sliced; its passes depend on all samples");
    const std::string ext = std::filesystem::path(o.output).extension().string();
    if (ext != ".pfm" && ext != ".exr")
        throw rt::InputError({"<command line>"},
                             "--slice: give a .pfm or .exr --output (the slice's linear sums, 32-bit float)");
    return slice;
}

// Every file the run will write is checked before the render's time is spent on it.
void check_outputs(const rt::app::Options& o, const std::string& output, bool window, bool sliced,
                   const std::string& scene_path) {
    if (!window || !o.output.empty()) check_output(output, scene_path);
    if (!o.samples_map.empty()) {
        std::error_code e1, e2;
        if (std::filesystem::weakly_canonical(o.samples_map, e1) == std::filesystem::weakly_canonical(output, e2) &&
            !e1 && !e2)
            throw rt::InputError({o.samples_map},
                                 "--samples-map names the output image's file; give the heat map another name");
        check_output(o.samples_map, scene_path);
    }
    if (sliced) check_output(output + ".slice", scene_path);
}

// Load and build times, for --stats.
struct Times {
    double load_ms = 0.0, build_ms = 0.0;
};

// Renders samples [first, last) of the slice to output (a PFM of sums) and its sidecar.
int render_slice(const rt::app::Options& o, const rt::Scene& scene, const rt::SceneSettings& rs,
                 const rt::app::Slice& slice, const std::string& output, const std::string& scene_path, Times times) {
    rt::app::SliceInfo info;
    info.scene = rt::app::scene_hash(scene_path, scene, rs);
    info.k = slice.k;
    info.n = slice.n;
    info.spp = rs.spp;
    info.width = rs.width;
    info.height = rs.height;
    info.white = rs.white;
    info.gamma = rs.gamma;
    rt::app::slice_range(rs.spp, slice, info.first, info.last);
    rt::Image sums(rs.width, rs.height);
    const rt::RenderResult r =
        rt::render_samples(scene, rs, info.first, info.last, sums, nullptr, {}, &rt::app::cancel_flag());
    if (r.cancelled) throw rt::Cancelled();
    rt::app::write_slice(output, sums, info, &rt::app::cancel_flag());
    std::error_code ec;
    std::cout << "wrote " << std::filesystem::absolute(output, ec).string() << " (slice " << slice.k << " of "
              << slice.n << ": samples " << info.first << " to " << info.last << " of " << rs.spp
              << ", linear sums) and its .slice\n";
    if (o.stats) rt::app::print_stats(scene, rs, r.stats, r.seconds, times.load_ms, times.build_ms);
    return 0;
}

// The headless render: progress on stderr, the image (and the samples map) written.
// --error renders up to this many times the spp the pilots planned, while
// the running estimate stays above the target.
constexpr int error_spp_factor = 8;

// A budget's choice and what it was asked (--time, --error).
struct Budgeted {
    rt::BudgetChoice choice;
    rt::BudgetSettings budget;
    double deadline = 0.0;  // --time: seconds left for the render itself
};

int render_to_file(const rt::app::Options& o, const rt::Scene& scene, const rt::SceneSettings& rs,
                   const std::string& output, Times times, const Budgeted* by_budget) {
    const int tile = std::max(1, rs.tile);
    // Adaptive passes: the progress counts every pass's tiles as if no pixel stopped (an upper bound).
    int passes = rt::ProgressiveRender::pass_count(rs, rt::Schedule::Whole);
    // A time budget's line counts by its clock (progress_figures): no tiles.
    // An error target's passes, each the image's and its witness's, double
    // from a quarter of the plan to 8 times it.
    if (by_budget) passes = by_budget->deadline > 0.0 ? 0 : 2 * (1 + int(std::ceil(std::log2(8.0 * error_spp_factor))));
    Progress progress(((rs.width + tile - 1) / tile) * ((rs.height + tile - 1) / tile) * passes,
                      by_budget ? by_budget->deadline : 0.0, by_budget != nullptr);
    const auto on_tile = [&](const rt::Tile&) { progress.tile_done(); };
    int done = rs.spp;
    rt::RenderResult result;
    std::string budget_lines;
    if (by_budget) {
        const bool by_time = by_budget->budget.time > 0.0f;
        const int most = by_time ? 65536 : std::min(65536, std::max(2, error_spp_factor * rs.spp));
        rt::BudgetRender b = rt::render_to_budget(scene, by_budget->choice, by_budget->budget, by_budget->deadline,
                                                  most, on_tile, &rt::app::cancel_flag());
        result = std::move(b.result);
        done = b.samples;
        const std::string sw = rt::switch_line(by_budget->choice, b, by_budget->budget);
        if (!sw.empty()) budget_lines += sw + "\n";
        char est[64];
        std::snprintf(est, sizeof est, "%.3g %%", 100.0 * b.estimate);
        if (by_time) {
            char doubled[64] = "";
            if (b.doubled_share > 0.0)
                std::snprintf(doubled, sizeof doubled, " (%d at %.0f %% of the pixels)", 2 * done,
                              100.0 * b.doubled_share);
            budget_lines += "time budget: " + std::to_string(done) + " spp" + doubled +
                            (done >= 2 ? std::string(", estimated error ") + est : std::string()) +
                            " (the pilots planned " + std::to_string(rs.spp) +
                            (b.switched ? " of the method first chosen" : "") + ")\n";
        } else {
            budget_lines += std::string("error target: ") + (b.met ? "met, " : "not met, ") + "estimated " + est +
                            " at " + std::to_string(done) + " spp (the pilots planned " + std::to_string(rs.spp) +
                            (b.switched ? " of the method first chosen" : "") +
                            (b.met ? "" : "; the most allowed is " + std::to_string(b.most) + " spp") + ")\n";
        }
    } else {
        result = rt::render(scene, rs, on_tile, &rt::app::cancel_flag());
    }
    progress.finish();
    std::cout << budget_lines;
    if (result.cancelled) throw rt::Cancelled();
    rt::write_image(output, result.image, {rs.white, rs.gamma}, &rt::app::cancel_flag(), rs.threads, o.exr);
    std::error_code ec;
    std::cout << "wrote " << std::filesystem::absolute(output, ec).string() << '\n';
    if (!o.samples_map.empty()) {
        rt::write_image(o.samples_map, rt::samples_heat_map(result.samples, rs.width, rs.height, rs.spp), {1.0f, 1.0f},
                        &rt::app::cancel_flag(), rs.threads);
        std::cout << "wrote " << std::filesystem::absolute(o.samples_map, ec).string() << " (samples per pixel, 1 to "
                  << rs.spp << " on a log scale)\n";
    }
    if (o.stats) {
        rt::SceneSettings taken = rs;  // a budget's render may stop short of the spp chosen, or go past it
        taken.spp = done;
        rt::app::print_stats(scene, taken, result.stats, result.seconds, times.load_ms, times.build_ms, result.samples);
    }
    return 0;
}

int run(int argc, char** argv) {
    rt::app::install_signal_handlers();
    const rt::app::Options o = rt::app::parse_options(argc, argv);
    if (o.help) return 0;
    if (!o.merge.empty()) return merge(o);

    const auto t_load = Clock::now();
    const std::string scene_path = rt::app::resolve_scene(o.scene, argv[0]);
    current_scene = scene_path;
    rt::SceneFile file = rt::load_scene(scene_path, &rt::app::cancel_flag());
    rt::app::apply_options(o, file);
    rt::Scene& scene = file.scene;
    const rt::SceneSettings& settings = file.render;
    warn_about(file, scene_path);
    const rt::app::Slice slice = slice_of(o, settings);
    if (slice.n > 0 && (settings.time > 0.0f || settings.error > 0.0f))
        throw rt::InputError({"<command line>"},
                             "--slice with a budget (--time, --error, or the scene's [render] "
                             "time or error): each slice would choose on its own; give the "
                             "method and --spp instead");
    const std::string output = o.output.empty() ? scene.name + ".png" : o.output;

    bool window = false;
#if RT_WINDOW
    if (!o.headless && slice.n == 0) {
        window = rt::app::display_available();
        if (!window) std::cout << "no display: rendering to a file instead of a window" << std::endl;
    }
#else
    if (!o.headless) std::cout << "built without SFML: rendering to a file instead of a window" << std::endl;
#endif
    check_outputs(o, output, window, slice.n > 0, scene_path);
    rt::check_memory(rt::estimate_memory(scene, settings, window), rt::memory_limit(), scene_path);

    bool rewritten = false;
    scene.prepare(settings, prepare_progress(rewritten));
    if (rewritten) std::fprintf(stderr, "\n");
    Times times;
    times.build_ms = scene.aggregate().build_ms();
    times.load_ms = ms_since(t_load) - times.build_ms;
    std::optional<Budgeted> by_budget;  // --time, --error: what the render checks its estimate with
    std::string chosen;                 // what the budget chose, in one line
    if (settings.time > 0.0f || settings.error > 0.0f) {
        // The budget: pilots choose the method and spp (render/budget.h).
        rt::BudgetSettings budget;
        budget.time = settings.time > 0.0f ? std::max(0.0f, settings.time - float(ms_since(t_load)) / 1000.0f) : 0.0f;
        budget.error = settings.error;
        if (settings.time > 0.0f && !(budget.time > 0.0f)) budget.time = 1e-6f;  // loading took it all: 1 spp
        const rt::BudgetChoice choice = rt::choose_by_budget(scene, settings, budget, &rt::app::cancel_flag());
        chosen = rt::choice_line(choice, budget);
        std::cout << "chose " << chosen << std::endl;
        if (o.explain) std::cout << rt::explain_text(choice, budget);
        file.render = choice.settings;
        by_budget = Budgeted{choice, budget, 0.0};
        if (settings.time > 0.0f)
            by_budget->deadline = std::max(1e-6, double(settings.time) - double(ms_since(t_load)) / 1000.0);
    }

#if RT_WINDOW
    if (window) {
        rt::RayStats stats;
        double seconds = 0.0;
        rt::SceneSettings used = settings;
        rt::app::ChosenBudget chose;
        if (by_budget) {
            const rt::BudgetCandidate& c = by_budget->choice.candidates[by_budget->choice.chosen];
            chose = {chosen, by_budget->deadline, c.variance, c.bias2};
        }
        const int status = rt::app::run_window(scene, o, scene_path, stats, seconds, used, chose);
        if (o.stats) {
            if (seconds > 0.0)
                rt::app::print_stats(scene, used, stats, seconds, times.load_ms, times.build_ms);
            else
                std::printf("stats: no render finished before the window closed\n");
        }
        return status;
    }
#endif
    if (slice.n > 0) return render_slice(o, scene, settings, slice, output, scene_path, times);
    return render_to_file(o, scene, settings, output, times, by_budget ? &*by_budget : nullptr);
}

// Whether the command line asks for the window: then an error that stops the
// program before it opens is shown in a window too (double-clicked, the
// program has no terminal for stderr).
bool wants_window(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--headless" || a == "--help" || a == "-h" || a == "--version") return false;
        // Batch work (GNU parallel, a job queue) never opens a window, not even for an error.
        if (a.rfind("--merge", 0) == 0 || a.rfind("--slice", 0) == 0) return false;
    }
    return true;
}

void report_in_window([[maybe_unused]] int argc, [[maybe_unused]] char** argv,
                      [[maybe_unused]] const std::string& message) {
#if RT_WINDOW
    // Only without a terminal (started from the desktop): from a shell, stderr
    // has said it, and a modal window would hold the shell until a key.
    if (wants_window(argc, argv) && !stderr_is_terminal() && rt::app::display_available()) rt::app::show_error(message);
#endif
}

}  // namespace

namespace rt::app {

int program(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const rt::Cancelled&) {
        std::cerr << "\ninterrupted by " << rt::app::cancel_signal_name() << ": no image written\n";
        return rt::app::cancelled_status();
    } catch (const rt::InputError& e) {
        std::cerr << e.what() << '\n';
        report_in_window(argc, argv, e.what());
    } catch (const std::bad_alloc&) {
        // What the memory check before the render could not foresee.
        std::cerr
            << "\n"
            << (current_scene.empty() ? "" : current_scene + ": ")
            << "error: out of memory; lower --spheres, the meshes' triangles, --threads, or --width and --height\n";
    } catch (const std::system_error& e) {
        if (e.code() == std::errc::resource_unavailable_try_again)
            std::cerr << (current_scene.empty() ? "" : current_scene + ": ") << "error: cannot start another thread ("
                      << e.what() << "); lower --threads\n";
        else
            std::cerr << "error: " << e.what() << '\n';
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
    }
    return 1;
}

}  // namespace rt::app
