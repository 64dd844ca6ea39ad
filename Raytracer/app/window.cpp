#include "window.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <SFML/Graphics.hpp>
#ifndef _WIN32
#include <sys/stat.h>
#endif
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "base/error.h"
#include "io/atomic_file.h"
#include "io/image_file.h"
#include "io/scene_loader.h"
#include "render/adaptive.h"
#include "render/progressive.h"
#include "render/render.h"
#include "scene/memory_estimate.h"
#include "scene_text.h"
#include "signals.h"
#include "window_text.h"

namespace rt::app {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The keys, as the help overlay (two aligned columns) and stdout show them.
const char* const keys[][2] = {
    {"S", "save the render (scene size, as headless) beside the scene file"},
    {"P", "print this view's [camera] block, to paste into the scene file"},
    {"R", "restart the render"},
    {"C", "reset the camera to the scene's"},
    {"O", "orthographic / perspective"},
    {"B", "next structure: none, bvh, mix"},
    {"I", "Whitted / path tracing"},
    {"+ / -", "double / halve the samples per pixel (+ continues with random, sobol, unless adaptive)"},
    {"] / [", "double / halve the light samples per area light (restarts)"},
    {"drag", "orbit around the look-at point (across the window: 180 degrees)"},
    {"wheel", "zoom"},
    {"H", "show / hide this help"},
    {"Esc", "quit"},
};

std::string keys_text(bool descriptions) {
    std::string s;
    for (const auto& k : keys) s += std::string(s.empty() ? "" : "\n") + (descriptions ? k[1] : k[0]);
    return s;
}

// A finished tile, tone-mapped, on its way from a worker to the window.
struct TileImage {
    Tile rect;                       // in window-image pixels
    std::vector<std::uint8_t> rgba;  // rect's pixels
};

// rect of the window's image, tone-mapped from image, whose pixel (x / step,
// y / step) covers window pixel (x, y) (step > 1: a coarse pass).
TileImage tone_mapped(const Image& image, const Tile& rect, int step, const ToneMap& tm) {
    TileImage ti;
    ti.rect = rect;
    ti.rgba.resize(std::size_t(rect.x1 - rect.x0) * std::size_t(rect.y1 - rect.y0) * 4);
    std::size_t i = 0;
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const glm::vec3& c = image.at(std::min(x / step, image.width - 1), std::min(y / step, image.height - 1));
            ti.rgba[i++] = encode_channel(c.r, tm);
            ti.rgba[i++] = encode_channel(c.g, tm);
            ti.rgba[i++] = encode_channel(c.b, tm);
            ti.rgba[i++] = 255;
        }
    return ti;
}

class Preview {
public:
    Preview(Scene& scene, const SceneSettings& settings, const Options& o, std::string scene_path, ChosenBudget chosen)
        : scene_(scene),
          o_(o),
          full_(settings),
          chosen_(std::move(chosen)),
          chosen_for_(settings),
          initial_camera_(scene.camera),
          file_camera_(scene.camera),
          scene_path_(std::move(scene_path)),
          file_stamp_(stamp()) {}
    ~Preview() {
        stop_loading();
        stop();
    }

    int run();
    const SceneSettings& settings() const { return full_; }  // as last rendered (B, + and - change them)
    int cut_at() const { return cut_at_; }                   // where a time budget stopped it; 0: it did not
    int planned_spp() const { return cut_at_ ? cut_at_.load() : full_.spp; }  // the spp it ends at

private:
    // resume: continue from the last complete pass's sums (a progressive
    // sampler, only spp raised since); otherwise a render from sample 0.
    void start(bool coarse, bool resume = false);
    void stop();
    void worker(bool coarse, int step, bool resume);
    void handle(const sf::Event& e);
    void handle_key(sf::Keyboard::Key key);  // the keys of --help's footer and the H overlay
    void orbit(const sf::Vector2i& now);     // a drag to now turns the camera about its look_at
    void upload();
    void draw();
    void update_title();
    // The render's settings in one line ("whitted | 16 spp | 2 light samples | ..."),
    // and its progress ("pass 3: 4/16 spp | 35% | 3.1 s, about 5.2 s left | ...").
    std::string state_text() const;
    std::string progress_text() const;
    // A budget's figures while its choice renders (empty otherwise): the
    // estimated error at the samples done, and where a time budget stopped it.
    std::string budget_text() const;
    double fraction_done() const;
    // A message over the image for a few seconds (a save, P), red for an error.
    void notify(const std::string& message, bool error = false);
    std::string save_path() const;
    void print_camera();
    // Live reload: the scene file's modification time and size, polled.
    struct Stamp {
        fs::file_time_type time{};
        std::uintmax_t size = 0;
        std::uint64_t inode = 0;
        bool operator==(const Stamp&) const = default;
    };
    Stamp stamp() const;
    void reload_if_changed();
    void start_loading();
    void stop_loading();
    void finish_loading();
    void size_texture();
    bool save(const std::string& path);
    void layout();

    Scene& scene_;
    Options o_;
    SceneSettings full_;        // the settings of the real render; coarse passes change a copy
    ChosenBudget chosen_;       // what a budget chose, its line empty without one
    SceneSettings chosen_for_;  // the settings it chose: chosen_ is shown while full_ renders them
    bool showing_choice() const {
        return !chosen_.line.empty() && full_.integrator == chosen_for_.integrator &&
               full_.light_samples == chosen_for_.light_samples && full_.light_strategy == chosen_for_.light_strategy &&
               full_.spp == chosen_for_.spp && full_.sampler == chosen_for_.sampler;
    }
    CameraSettings initial_camera_;  // the scene's camera, for C
    CameraSettings file_camera_;     // the camera as the file has it: a reload keeps the orbit while this is unchanged
    std::string scene_path_;
    Stamp file_stamp_;
    Clock::time_point last_poll_;
    std::string load_error_;  // the located error of the last reload that failed, shown until the next save
    // Live reload runs on its own thread, so that a slow load (a big mesh,
    // millions of spheres) leaves the window responsive and Esc stops it.
    std::thread loader_;
    std::atomic<bool> load_cancel_{false}, load_done_{false};
    std::optional<Scene> loaded_;    // the loader's result (read after join)
    SceneSettings loaded_settings_;  // what it was prepared with
    std::string loaded_error_;       // or why it failed
    // The settings a key changed: a reload keeps these and takes the rest from the file.
    bool chose_structure_ = false, chose_integrator_ = false, chose_spp_ = false, chose_light_samples_ = false,
         chose_projection_ = false;
    sf::RenderWindow window_;
    sf::Texture texture_;
    sf::Sprite sprite_;
    sf::Font font_;
    bool has_font_ = false, show_help_ = false;
    std::string notice_;  // notify()'s message, shown until notice_until_
    bool notice_error_ = false;
    Clock::time_point notice_until_;

    std::thread thread_;
    std::atomic<bool> cancel_{false}, finished_{false};
    std::atomic<int> samples_done_{0};    // samples per pixel in the image so far
    std::atomic<int> cut_at_{0};          // the samples a time budget stopped the render at; 0: not stopped
    std::atomic<double> converged_{0.0};  // adaptive sampling: the share of pixels that stopped
    Image kept_sums_;       // the sums after the last complete full-resolution pass (worker writes; read after join)
    int kept_samples_ = 0;  // the samples in kept_sums_; 0: nothing to resume
    std::atomic<int> pass_samples_{0};  // samples of the pass in progress
    std::atomic<int> pass_tiles_done_{0};
    std::atomic<int> pass_tiles_{1};
    std::atomic<double> mrays_{0.0};
    std::mutex mutex_;  // guards queue_, in_flight_, shown_ and shown_coarse_
    std::vector<TileImage> queue_;
    Image shown_;                // the render's linear pixels at the scene's size, as the tiles arrive
    bool shown_coarse_ = false;  // shown_ holds a coarse pass (one sample per 4 x 4 pixels)
    std::vector<Tile> in_flight_;
    Clock::time_point started_;
    double finished_seconds_ = 0.0;
    std::atomic<double> first_pass_seconds_{0.0};  // when the whole image first showed, at 1 spp
public:
    RayStats last_stats_;        // of the last full render that finished (worker writes, read after join)
    double last_seconds_ = 0.0;  // its render time, all passes
private:
    bool dragging_ = false;
    bool reported_ = false;  // the finished render's "rendered" line is printed
    sf::Vector2i drag_from_;
    Clock::time_point last_title_;
};

void Preview::stop() {
    cancel_ = true;
    if (thread_.joinable()) thread_.join();
    cancel_ = false;
    std::lock_guard lock(mutex_);
    in_flight_.clear();
}

// coarse: one sample on a grid 4 times coarser, for while the camera moves.
void Preview::start(bool coarse, bool resume) {
    stop();
    resume = resume && !coarse && kept_samples_ > 0 && kept_samples_ <= full_.spp && !(full_.noise > 0.0f);
    converged_ = 0.0;
    if (!resume) kept_samples_ = 0;
    {
        std::lock_guard lock(mutex_);
        queue_.clear();
        shown_ = Image(full_.width, full_.height);  // black until rendered: a save shows what is done
        shown_coarse_ = coarse;
        if (resume) {
            // The image so far stays on screen (one tile: the whole image).
            for (std::size_t i = 0; i < shown_.pixels.size(); ++i)
                shown_.pixels[i] = kept_sums_.pixels[i] / float(kept_samples_);
            queue_.push_back(tone_mapped(shown_, {0, 0, full_.width, full_.height}, 1, {full_.white, full_.gamma}));
        }
    }
    finished_ = false;
    reported_ = false;
    samples_done_ = resume ? kept_samples_ : 0;
    cut_at_ = 0;
    mrays_ = 0.0;  // not the previous render's speed
    started_ = Clock::now();
    const int step = coarse ? 4 : 1;
    thread_ = std::thread([this, coarse, step, resume] { worker(coarse, step, resume); });
}

void Preview::worker(bool coarse, int step, bool resume) {
    // The pass's own job: the scene is not written to render differently.
    RenderSettings rs = full_;
    rs.width = std::max(1, full_.width / step);
    rs.height = std::max(1, full_.height / step);
    const int tile = std::max(1, rs.tile);
    pass_tiles_ = ((rs.width + tile - 1) / tile) * ((rs.height + tile - 1) / tile);
    Image image(rs.width, rs.height);
    const ToneMap tm{full_.white, full_.gamma};
    auto scaled = [&](const Tile& t) {
        return Tile{t.x0 * step, t.y0 * step, std::min(full_.width, t.x1 * step), std::min(full_.height, t.y1 * step)};
    };
    auto started = [&](const Tile& t) {
        std::lock_guard lock(mutex_);
        in_flight_.push_back(scaled(t));
    };
    auto finished = [&](const Tile& t) {
        // Tone-map here, on the worker: the window thread never reads image,
        // which the next pass overwrites.
        const Tile big = scaled(t);
        TileImage ti = tone_mapped(image, big, step, tm);
        std::lock_guard lock(mutex_);
        for (int y = big.y0; y < big.y1; ++y)
            for (int x = big.x0; x < big.x1; ++x)
                shown_.at(x, y) = image.at(std::min(x / step, rs.width - 1), std::min(y / step, rs.height - 1));
        const auto it = std::find_if(in_flight_.begin(), in_flight_.end(),
                                     [&](const Tile& f) { return f.x0 == big.x0 && f.y0 == big.y0; });
        if (it != in_flight_.end()) in_flight_.erase(it);
        queue_.push_back(std::move(ti));
        ++pass_tiles_done_;
    };
    // Passes of 1, 1, 2, 4, ... samples: the whole image at 1 spp first.
    // Adaptive sampling (not in coarse passes) takes render()'s passes.
    if (coarse) {
        rs.spp = 1;
        rs.noise = 0.0f;
    }
    const int spp = rs.spp;
    const int from = resume ? kept_samples_ : 0;
    ProgressiveRender passes(rs, Schedule::Doubling, from, resume ? kept_sums_ : Image{});
    RayStats total;
    double seconds = 0;
    if (resume)
        std::printf("continuing from %d spp to %d spp (%s sampler: the samples done stay)\n", from, spp,
                    name(rs.sampler));
    // A time budget's render stops at its seconds: the pass that the rate so
    // far says would end later is cut to what fits (render_to_budget's rule).
    const bool timed = !coarse && showing_choice() && chosen_.seconds > 0.0 && !passes.adaptive();
    const auto t_render = Clock::now();
    while (!passes.done()) {
        const int first = passes.samples_done();
        if (timed && first > 0) {
            const double spent = std::chrono::duration<double>(Clock::now() - t_render).count();
            const int last = passes.next_last(), fits = samples_in_time(first, last, spent, chosen_.seconds - spent);
            if (fits < last) {
                passes.stop_at(fits);
                cut_at_ = fits;
                if (passes.done()) break;
            }
        }
        pass_samples_ = passes.next_last() - first;
        pass_tiles_done_ = 0;
        const RenderResult r = passes.next_pass(scene_, image, finished, &cancel_, started);
        if (r.cancelled) return;
        if (passes.adaptive()) converged_ = passes.converged();
        total += r.stats;
        seconds += r.seconds;
        mrays_ = seconds > 0 ? double(total.rays()) / seconds / 1e6 : 0.0;
        if (first == 0) first_pass_seconds_ = std::chrono::duration<double>(Clock::now() - started_).count();
        samples_done_ = passes.samples_done();
        if (!coarse && !passes.adaptive()) {
            kept_sums_ = passes.sums();
            kept_samples_ = passes.samples_done();
        }
    }
    finished_seconds_ = std::chrono::duration<double>(Clock::now() - started_).count();
    if (!coarse) {
        last_stats_ = total;
        last_seconds_ = seconds;
    }
    finished_ = !coarse;
}

void Preview::layout() {
    // Fit the image in the window keeping its aspect (letterbox); never stretch.
    const sf::Vector2u ws = window_.getSize();
    window_.setView(sf::View(sf::FloatRect(0, 0, float(ws.x), float(ws.y))));
    const float s = std::min(float(ws.x) / float(full_.width), float(ws.y) / float(full_.height));
    sprite_.setScale(s, s);
    sprite_.setPosition(std::round((float(ws.x) - s * float(full_.width)) / 2),
                        std::round((float(ws.y) - s * float(full_.height)) / 2));
}

void Preview::upload() {
    std::vector<TileImage> tiles;
    {
        std::lock_guard lock(mutex_);
        tiles.swap(queue_);
    }
    for (const TileImage& t : tiles)
        texture_.update(t.rgba.data(), unsigned(t.rect.x1 - t.rect.x0), unsigned(t.rect.y1 - t.rect.y0),
                        unsigned(t.rect.x0), unsigned(t.rect.y0));
}

void Preview::draw() {
    window_.clear(sf::Color(24, 24, 24));
    window_.draw(sprite_);
    {
        std::lock_guard lock(mutex_);
        const float s = sprite_.getScale().x;
        for (const Tile& t : in_flight_) {
            sf::RectangleShape r(sf::Vector2f(float(t.x1 - t.x0) * s - 2, float(t.y1 - t.y0) * s - 2));
            r.setPosition(sprite_.getPosition() + sf::Vector2f(float(t.x0) * s + 1, float(t.y0) * s + 1));
            r.setFillColor(sf::Color::Transparent);
            r.setOutlineColor(sf::Color(255, 200, 40));
            r.setOutlineThickness(1);
            window_.draw(r);
        }
    }
    if (!has_font_) return;
    const sf::Vector2u ws = window_.getSize();
    // About 7.5 pixels per character of DejaVu Sans at 14 pixels.
    const std::size_t columns = std::max<std::size_t>(20, std::size_t((float(ws.x) - 24.0f) / 7.5f));
    const bool choice = showing_choice();
    const float strip = choice ? 40.0f : 22.0f;  // the status strip's height, at the bottom: two lines with a budget
    auto boxed = [&](sf::Text& text, float bottom, sf::Color fill) {
        const sf::FloatRect b = text.getLocalBounds();
        text.setPosition(12.0f, std::round(bottom - b.height - b.top - 8.0f));
        const sf::FloatRect g = text.getGlobalBounds();
        sf::RectangleShape bg(sf::Vector2f(g.width + 16, g.height + 16));
        bg.setPosition(g.left - 8, g.top - 8);
        bg.setFillColor(fill);
        window_.draw(bg);
        window_.draw(text);
        return g.top - 8.0f;
    };
    float above = float(ws.y) - strip;
    if (!load_error_.empty()) {
        sf::Text text(wrap(load_error_, columns), font_, 14);
        text.setFillColor(sf::Color(255, 120, 100));
        above = boxed(text, above - 6.0f, sf::Color(0, 0, 0, 210));
    }
    if (!notice_.empty() && Clock::now() < notice_until_) {
        sf::Text text(wrap(notice_, columns), font_, 14);
        text.setFillColor(notice_error_ ? sf::Color(255, 120, 100) : sf::Color(200, 240, 200));
        boxed(text, above - 6.0f, sf::Color(0, 0, 0, 210));
    }
    // The status strip: a progress bar behind one line of text.
    sf::RectangleShape band(sf::Vector2f(float(ws.x), strip));
    band.setPosition(0, float(ws.y) - strip);
    band.setFillColor(sf::Color(0, 0, 0, 200));
    window_.draw(band);
    sf::RectangleShape bar(sf::Vector2f(float(ws.x) * float(fraction_done()), 3.0f));
    bar.setPosition(0, float(ws.y) - 3.0f);
    bar.setFillColor(finished_ ? sf::Color(90, 200, 120) : sf::Color(255, 200, 40));
    window_.draw(bar);
    sf::Text status(progress_text() + "   H: keys", font_, 13);
    status.setFillColor(sf::Color(230, 230, 230));
    status.setPosition(8, float(ws.y) - strip + 2);
    window_.draw(status);
    if (choice) {
        sf::Text why("chose " + chosen_.line, font_, 13);
        why.setFillColor(sf::Color(200, 220, 255));
        why.setPosition(8, float(ws.y) - strip + 20);
        window_.draw(why);
    }
    if (show_help_) {
        // Two columns: a proportional font cannot align one with spaces. The
        // state first, then the keys.
        std::string state = "scene\nrender\nworld\n",
                    values = scene_path_ + "\n" + state_text() +
                             "\nright-handed, +y up: a camera looking along +z has +x on its left\n";
        for (const Scene::MeshPlacement& m : scene_.mesh_placements()) {
            const std::string text = wrap(mesh_bounds_text(m), std::max<std::size_t>(40, columns - 12));
            values += text + "\n";
            // "mesh" beside the text's first line, blank beside the lines it wraps to.
            state += "mesh\n" + std::string(std::size_t(std::count(text.begin(), text.end(), '\n')), '\n');
        }
        state += "\n", values += "\n";
        sf::Text names(state + keys_text(false), font_, 14), what(values + keys_text(true), font_, 14);
        names.setPosition(12, 10);
        what.setPosition(12 + names.getGlobalBounds().width + 14, 10);
        const sf::FloatRect a = names.getGlobalBounds(), b = what.getGlobalBounds();
        sf::RectangleShape bg(sf::Vector2f(b.left + b.width - a.left + 16, std::max(a.height, b.height) + 16));
        bg.setPosition(a.left - 8, a.top - 8);
        bg.setFillColor(sf::Color(0, 0, 0, 190));
        window_.draw(bg);
        window_.draw(names);
        window_.draw(what);
    }
}

void Preview::notify(const std::string& message, bool error) {
    notice_ = message;
    notice_error_ = error;
    notice_until_ = Clock::now() + std::chrono::seconds(error ? 8 : 4);
}

std::string Preview::state_text() const {
    std::string s = std::string(name(full_.integrator)) + " | " + std::to_string(full_.spp) + " spp";
    if (!scene_.area_lights.empty())
        s += " | " + std::to_string(full_.light_samples) +
             (full_.light_samples == 1 ? " light sample" : " light samples");
    s += std::string(" | ") + name(full_.sampler);
    if (full_.noise > 0.0f) {
        char buf[64];
        std::snprintf(buf, sizeof buf, ", noise %g: %.0f%% converged", double(full_.noise), 100.0 * converged_.load());
        s += buf;
    }
    return s + " | " + name(full_.structure) +
           (full_.structure == Structure::None ? "" : std::string("/") + name(full_.bvh.builder)) + " | " +
           name(scene_.camera.projection);
}

double Preview::fraction_done() const {
    if (finished_) return 1.0;
    const double pass_part = double(pass_tiles_done_) / std::max(1, pass_tiles_.load()) * pass_samples_;
    return std::min(1.0, (samples_done_ + pass_part) / std::max(1, planned_spp()));
}

std::string Preview::progress_text() const {
    const double elapsed =
        finished_ ? finished_seconds_ : std::chrono::duration<double>(Clock::now() - started_).count();
    const double fraction = fraction_done();
    char buf[200];
    if (finished_)
        std::snprintf(buf, sizeof buf, "done: %d spp in %.1f s | %.1f Mrays/s", planned_spp(), elapsed, mrays_.load());
    else if (fraction <= 0.0 || elapsed < 0.5)  // nothing to estimate from yet
        std::snprintf(buf, sizeof buf, "%.0f%% | %d/%d spp | %.1f s | %.1f Mrays/s", 100 * fraction,
                      samples_done_.load(), full_.spp, elapsed, mrays_.load());
    else
        std::snprintf(buf, sizeof buf, "%.0f%% | %d/%d spp | %.1f s, about %.1f s left | %.1f Mrays/s", 100 * fraction,
                      samples_done_.load(), full_.spp, elapsed, elapsed * (1 - fraction) / fraction, mrays_.load());
    return buf + budget_text();
}

std::string Preview::budget_text() const {
    if (!showing_choice()) return {};
    // The pilots' model at the samples done (render/budget.h): the window
    // renders one stream, whose half-buffers would overstate Sobol's noise.
    const double e = std::sqrt(chosen_.bias2 + chosen_.variance / double(std::max(1, samples_done_.load())));
    char buf[160];
    std::snprintf(buf, sizeof buf, " | estimated error %.3g %%", 100.0 * e);
    std::string s = buf;
    if (cut_at_ > 0) {
        std::snprintf(buf, sizeof buf, " | time budget: stopped at %d of the %d spp chosen", cut_at_.load(), full_.spp);
        s += buf;
    }
    return s;
}

// Short, so that a title bar shows it whole: the scene, the integrator and
// the percentage (the status strip and H say the rest). Without a font the
// title carries the state and progress too.
void Preview::update_title() {
    std::string title;
    if (!load_error_.empty())
        title = "raytracer: " + load_error_ + " (the last good image is shown)";
    else if (loader_.joinable())
        title = "raytracer: " + scene_.name + " | reloading the scene file";
    else {
        char pct[32];
        std::snprintf(pct, sizeof pct, "%.0f%%", 100.0 * fraction_done());
        title = "raytracer: " + scene_.name + " | " + name(full_.integrator) +
                (showing_choice() ? std::string(full_.time > 0.0f ? " (chosen for --time)" : " (chosen for --error)")
                                  : std::string()) +
                " | " + (finished_ ? std::string("done") : std::string(pct));
        if (!has_font_) {
            title += " | " + progress_text() + " | " + state_text();
            if (showing_choice()) title += " | chose " + chosen_.line;
        }
    }
    window_.setTitle(title);
}

// The render's own pixels at the scene's size, tone-mapped as headless (the
// same PNG, byte for byte, once the render is complete); never the window's
// overlays, letterbox or size. Mid-render it saves the samples done so far.
bool Preview::save(const std::string& path) {
    Image copy;
    bool coarse;
    {
        std::lock_guard lock(mutex_);
        copy = shown_;
        coarse = shown_coarse_;
    }
    const int done = samples_done_;
    std::string what;
    if (coarse)
        what = "a coarse preview, one sample per 4 x 4 pixels";
    else if (finished_)
        what = std::to_string(full_.spp) + " samples per pixel";
    else
        what = "mid-render: " + std::to_string(done) + " of " + std::to_string(full_.spp) + " samples per pixel" +
               (pass_tiles_done_ > 0
                    ? ", " + std::to_string(done + pass_samples_) + " in the tiles of the pass in progress"
                    : "");
    try {
        write_image(path, copy, {full_.white, full_.gamma}, nullptr, full_.threads, o_.exr);
        std::error_code ec;
        const std::string where = fs::absolute(path, ec).string();
        std::cout << "saved " << where << " (" << what << "); P prints this view's [camera]" << std::endl;
        notify("saved " + where + " (" + what + ")\nP prints this view's [camera] to the terminal");
        return true;
    } catch (const InputError& e) {
        std::cerr << e.what() << std::endl;
        notify(e.what(), true);
        return false;
    }
}

// Where S saves: --output when given; else SCENE-window.png. A scene given
// as a path (a double-click passes one): beside it when its folder is
// writable, else in the pictures folder (XDG_PICTURES_DIR or ~/Pictures),
// else in the working directory. A scene named from a terminal (found in the
// shipped scenes/): in the working directory, else the pictures folder. The
// message says where; with none writable the write's error does. Writable
// as check_writable finds it: a temporary file can be made there.
std::string Preview::save_path() const {
    if (!o_.output.empty()) return o_.output;
    const std::string file = scene_.name + "-window.png";
    auto writable = [&](const fs::path& dir) {
        try {
            check_writable((dir / file).string());
            return true;
        } catch (const InputError&) {
            return false;
        }
    };
    std::vector<fs::path> dirs;
    std::error_code ec;
    const bool given_as_path = fs::path(o_.scene).has_parent_path() || fs::is_regular_file(o_.scene, ec);
    if (given_as_path)
        dirs.push_back(fs::absolute(scene_path_, ec).parent_path());
    else
        dirs.push_back(fs::current_path(ec));
    if (const char* p = std::getenv("XDG_PICTURES_DIR"); p && *p) dirs.emplace_back(p);
    if (const char* h = std::getenv("HOME"); h && *h) dirs.push_back(fs::path(h) / "Pictures");
    if (given_as_path) dirs.push_back(fs::current_path(ec));
    for (const fs::path& d : dirs)
        if (!d.empty() && writable(d)) return (d / file).string();
    return file;
}

// The current view as a [camera] block that loads back to the same view:
// every float printed with 9 significant digits, which round-trips it.
void Preview::print_camera() {
    const CameraSettings& c = scene_.camera;
    auto num = [](float x) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.9g", double(x));
        return std::string(buf);
    };
    auto v = [&](const glm::vec3& x) { return "[" + num(x.x) + ", " + num(x.y) + ", " + num(x.z) + "]"; };
    std::string block = "[camera]\ntype = \"" + std::string(name(c.projection)) + "\"\nposition = " + v(c.position) +
                        "\nlook_at = " + v(c.look_at) + "\nup = " + v(c.up) + "\nfov = " + num(c.fov) + "\n";
    if (c.view_height > 0.0f) block += "view_height = " + num(c.view_height) + "\n";
    if (c.aperture > 0.0f) block += "aperture = " + num(c.aperture) + "\n";
    if (c.focus_distance > 0.0f) block += "focus_distance = " + num(c.focus_distance) + "\n";
    std::cout << "# this view, to paste over the [camera] table of " << scene_path_ << "\n" << block << std::flush;
    notify("printed this view's [camera] block to the terminal (standard output)");
}

void Preview::handle_key(sf::Keyboard::Key key) {
    switch (key) {
        case sf::Keyboard::Escape:
            window_.close();
            return;
        case sf::Keyboard::S:  // the render's own pixels, not the texture: nothing to upload first
            save(save_path());
            return;
        case sf::Keyboard::P:
            print_camera();
            return;
        case sf::Keyboard::R:
            start(false);
            return;
        case sf::Keyboard::C:
        case sf::Keyboard::Home:
            stop();
            scene_.camera.position = initial_camera_.position;  // the projection (O) stays as chosen
            scene_.camera.look_at = initial_camera_.look_at;
            scene_.camera.up = initial_camera_.up;
            scene_.camera.view_height = initial_camera_.view_height;
            start(false);
            return;
        case sf::Keyboard::H:
            show_help_ = !show_help_;
            if (!has_font_ && show_help_)
                for (const auto& k : keys) std::printf("%-6s %s\n", k[0], k[1]);
            return;
        case sf::Keyboard::O:
            stop();
            chose_projection_ = true;
            scene_.camera.projection = scene_.camera.projection == Projection::Perspective ? Projection::Orthographic
                                                                                           : Projection::Perspective;
            start(false);
            return;
        case sf::Keyboard::B:
            stop();
            full_.structure = Structure((int(full_.structure) + 1) % 3);
            chose_structure_ = true;
            scene_.prepare(full_);
            start(false);
            return;
        case sf::Keyboard::I:
            stop();
            full_.integrator =
                full_.integrator == IntegratorKind::Whitted ? IntegratorKind::Path : IntegratorKind::Whitted;
            chose_integrator_ = true;
            start(false);
            return;
        case sf::Keyboard::Add:
        case sf::Keyboard::Equal:
        case sf::Keyboard::Subtract:
        case sf::Keyboard::Hyphen:
            stop();
            {
                const bool more = key == sf::Keyboard::Add || key == sf::Keyboard::Equal;
                full_.spp = more ? std::min(65536, full_.spp * 2) : std::max(1, full_.spp / 2);
                chose_spp_ = true;
                // A progressive sampler's samples stay valid for more samples: go on from them.
                start(false, more && progressive(full_.sampler));
            }
            return;
        case sf::Keyboard::RBracket:
        case sf::Keyboard::LBracket:
            stop();
            full_.light_samples = key == sf::Keyboard::RBracket ? std::min(4096, full_.light_samples * 2)
                                                                : std::max(1, full_.light_samples / 2);
            chose_light_samples_ = true;
            start(false);
            return;
        default:
            return;
    }
}

void Preview::orbit(const sf::Vector2i& now) {
    // A drag across the window turns the view by 180 degrees.
    const float per_pixel = 3.14159265f / float(std::max(1u, window_.getSize().x));
    const float yaw = -per_pixel * float(now.x - drag_from_.x), pitch = -per_pixel * float(now.y - drag_from_.y);
    drag_from_ = now;
    stop();
    CameraSettings& c = scene_.camera;
    const glm::vec3 up = glm::normalize(c.up), offset = c.position - c.look_at;
    const glm::vec3 right = glm::normalize(glm::cross(-offset, up));
    glm::vec3 moved = glm::angleAxis(yaw, up) * offset;
    const glm::vec3 pitched = glm::angleAxis(pitch, right) * moved;
    // Stop short of the poles, where up and the view would become parallel.
    if (std::abs(glm::dot(glm::normalize(pitched), up)) < 0.98f) moved = pitched;
    c.position = c.look_at + moved;
    start(true);
}

void Preview::handle(const sf::Event& e) {
    switch (e.type) {
        case sf::Event::Closed:
            window_.close();
            return;
        case sf::Event::Resized:
            layout();
            return;
        case sf::Event::KeyPressed:
            handle_key(e.key.code);
            return;
        case sf::Event::MouseButtonPressed:
            if (e.mouseButton.button == sf::Mouse::Left) {
                dragging_ = true;
                drag_from_ = {e.mouseButton.x, e.mouseButton.y};
            }
            return;
        case sf::Event::MouseButtonReleased:
            if (dragging_) {
                dragging_ = false;
                start(false);  // the camera stopped: refine
            }
            return;
        case sf::Event::MouseMoved:
            if (dragging_) orbit({e.mouseMove.x, e.mouseMove.y});
            return;
        case sf::Event::MouseWheelScrolled: {
            stop();
            zoom(scene_.camera, initial_camera_, std::pow(0.9f, e.mouseWheelScroll.delta));
            start(false);
            return;
        }
        default:
            return;
    }
}

Preview::Stamp Preview::stamp() const {
    std::error_code ec;
    Stamp s;
    s.time = fs::last_write_time(scene_path_, ec);
    s.size = fs::file_size(scene_path_, ec);
#ifndef _WIN32
    // The file's identity too: a file renamed over it within the clock's
    // granularity can have the same time and size.
    struct stat st {};
    if (::stat(scene_path_.c_str(), &st) == 0) s.inode = std::uint64_t(st.st_ino);
#endif
    return s;
}

// The texture and the sprite at the render's size (again after a reload that changed it).
void Preview::size_texture() {
    if (texture_.getSize() != sf::Vector2u(unsigned(full_.width), unsigned(full_.height))) {
        texture_.create(unsigned(full_.width), unsigned(full_.height));
        std::vector<std::uint8_t> black(std::size_t(full_.width) * std::size_t(full_.height) * 4, 0);
        for (std::size_t i = 3; i < black.size(); i += 4) black[i] = 255;
        texture_.update(black.data());
        sprite_.setTexture(texture_, true);
        layout();
    }
}

// Polled four times a second: the modification time and the size, which also
// catch editors that save by writing a new file and renaming it over. A
// change while a reload is still loading cancels it and loads again.
void Preview::reload_if_changed() {
    if (load_done_) finish_loading();
    const auto now = Clock::now();
    if (now - last_poll_ < std::chrono::milliseconds(250)) return;
    last_poll_ = now;
    const auto st = stamp();
    if (st == file_stamp_) return;
    file_stamp_ = st;
    stop_loading();
    start_loading();
}

// The loader thread: load, apply the options, check memory as at start (the
// current scene stays beside the new one until it is swapped in), prepare.
// Every failure becomes the message shown over the last good image.
void Preview::start_loading() {
    // The settings it is prepared with: the file's (options applied), but
    // what a key chose stays chosen.
    struct Kept {
        Structure structure;
        IntegratorKind integrator;
        int spp, light_samples;
        bool structure_chosen, integrator_chosen, spp_chosen, light_samples_chosen;
    } kept{full_.structure,  full_.integrator,  full_.spp,  full_.light_samples,
           chose_structure_, chose_integrator_, chose_spp_, chose_light_samples_};
    load_cancel_ = false;
    load_done_ = false;
    loaded_.reset();
    loaded_error_.clear();
    std::cout << "reloading " << scene_path_ << std::endl;
    loader_ = std::thread([this, kept] {
        try {
            SceneFile file = load_scene(scene_path_, &load_cancel_);
            apply_options(o_, file);
            Scene& fresh = file.scene;
            SceneSettings rs = file.render;
            if (kept.structure_chosen) rs.structure = kept.structure;
            if (kept.integrator_chosen) rs.integrator = kept.integrator;
            if (kept.spp_chosen) rs.spp = kept.spp;
            if (kept.light_samples_chosen) rs.light_samples = kept.light_samples;
            check_memory(estimate_memory(fresh, rs, true), memory_limit(), scene_path_);
            fresh.prepare(rs, [this](const char*, double) {
                if (load_cancel_ || cancel_flag()) throw Cancelled();
            });
            loaded_settings_ = rs;
            loaded_.emplace(std::move(fresh));
        } catch (const InputError& e) {
            loaded_error_ = e.what();
        } catch (const Cancelled&) {
            loaded_error_.clear();  // stopped: by a newer save, Esc or a signal
        } catch (const std::bad_alloc&) {
            loaded_error_ = scene_path_ +
                            ": error: out of memory while loading it; lower --spheres, the meshes' triangles, or "
                            "--width and --height";
        } catch (const std::exception& e) {
            loaded_error_ = scene_path_ + ": error: " + e.what();
        }
        load_done_ = true;
    });
}

void Preview::stop_loading() {
    if (!loader_.joinable()) return;
    load_cancel_ = true;
    loader_.join();
    load_done_ = false;
    loaded_.reset();
}

// On the window's thread, once the loader is done: swap the new scene in.
void Preview::finish_loading() {
    loader_.join();
    load_done_ = false;
    if (!loaded_) {
        if (!loaded_error_.empty()) {
            load_error_ = loaded_error_;  // keep rendering (or showing) the last good scene
            std::cerr << loaded_error_ << std::endl;
        }
        return;
    }
    Scene& fresh = *loaded_;
    const CameraSettings fresh_file_camera = fresh.camera;
    const CameraSettings& was = file_camera_;
    const bool camera_unchanged =
        fresh_file_camera.projection == was.projection && fresh_file_camera.position == was.position &&
        fresh_file_camera.look_at == was.look_at && fresh_file_camera.up == was.up &&
        fresh_file_camera.fov == was.fov && fresh_file_camera.view_height == was.view_height &&
        fresh_file_camera.aperture == was.aperture && fresh_file_camera.focus_distance == was.focus_distance;
    stop();
    if (camera_unchanged)
        fresh.camera = scene_.camera;  // keep the orbit and the projection chosen here
    else {
        if (chose_projection_) fresh.camera.projection = scene_.camera.projection;
        initial_camera_ = fresh.camera;
    }
    file_camera_ = fresh_file_camera;
    full_ = loaded_settings_;
    scene_ = std::move(fresh);
    loaded_.reset();
    load_error_.clear();
    size_texture();
    std::cout << "reloaded " << scene_path_ << std::endl;
    start(false);
}

int Preview::run() {
    // The window fits the image on the desktop; the image keeps its size and aspect.
    const sf::VideoMode desk = sf::VideoMode::getDesktopMode();
    const float fit = std::min(
        {1.0f, 0.9f * float(desk.width) / float(full_.width), 0.9f * float(desk.height) / float(full_.height)});
    window_.create(
        sf::VideoMode(unsigned(std::max(1.0f, full_.width * fit)), unsigned(std::max(1.0f, full_.height * fit))),
        "raytracer");
    window_.setFramerateLimit(60);
    // Centred on the screen: without a window manager SFML's default position
    // puts a wide window partly off-screen.
    window_.setPosition({int(desk.width - window_.getSize().x) / 2, int(desk.height - window_.getSize().y) / 2});
    keep_gl_driver_loaded();
    if (!texture_.create(unsigned(full_.width), unsigned(full_.height))) {
        std::cerr << "error: cannot create a " << full_.width << " x " << full_.height << " texture" << std::endl;
        return 1;
    }
    std::vector<std::uint8_t> black(std::size_t(full_.width) * std::size_t(full_.height) * 4, 0);
    for (std::size_t i = 3; i < black.size(); i += 4) black[i] = 255;
    texture_.update(black.data());
    sprite_.setTexture(texture_, true);
    layout();
    has_font_ = load_font(font_);
    if (!has_font_)
        std::cerr << "note: no font found (Debian: apt-get install fonts-dejavu-core); the status is in the title bar "
                     "and H prints the keys here"
                  << std::endl;

    start(false);
    int status = 0;
    while (window_.isOpen()) {
        for (sf::Event e; window_.pollEvent(e);) handle(e);
        reload_if_changed();
        if (cancel_flag()) {  // SIGINT, SIGTERM, SIGHUP: close as Esc does, with the signal's status
            window_.close();
            status = cancelled_status();
        }
        if (!window_.isOpen()) break;
        upload();
        const auto now = Clock::now();
        if (now - last_title_ > std::chrono::milliseconds(250)) {
            update_title();
            last_title_ = now;
        }
        if (finished_ && !reported_) {
            // One line per finished render (not coarse passes), the title
            // already saying so: scripts and tests wait for it.
            update_title();
            reported_ = true;
            char took[32];
            std::snprintf(took, sizeof took, "%.2f", finished_seconds_);
            std::cout << "rendered " << planned_spp() << " spp in " << took << " s: " << state_text() << budget_text()
                      << std::endl;
        }
        if (o_.exit_when_done && finished_) {
            // The last tiles may have arrived after this frame's upload.
            thread_.join();
            upload();
            update_title();
            if (!o_.output.empty() && !save(o_.output)) status = 1;  // as headless: a failed write is a failed run
            std::printf(
                "first pass (1 spp) shown after %.3f s, last pass (%d spp) after %.3f s: the first came at %.1f %% of "
                "the whole\n",
                first_pass_seconds_.load(), planned_spp(), finished_seconds_,
                100.0 * first_pass_seconds_.load() / std::max(1e-9, finished_seconds_));
            window_.close();
            break;
        }
        draw();
        window_.display();
    }
    stop_loading();
    stop();
    keep_gl_driver_loaded();  // what the driver loaded since the window opened
    return status;
}

}  // namespace

int run_window(Scene& scene, const Options& options, const std::string& scene_path, RayStats& stats, double& seconds,
               SceneSettings& used, const ChosenBudget& chosen) {
    quiet_sfml_notes();
    Preview p(scene, used, options, scene_path, chosen);
    const int status = p.run();
    stats = p.last_stats_;
    used = p.settings();
    if (p.cut_at() > 0) used.spp = p.cut_at();  // a time budget stopped it short
    seconds = p.last_seconds_;
    return status;
}

}  // namespace rt::app
