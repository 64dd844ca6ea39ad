#pragma once
// The live preview: an SFML window that shows the render tile by tile while
// worker threads render it, progressively refined. Only this file's thread
// touches SFML; workers hand finished tiles over through a queue.
#include "options.h"
#include "scene/scene.h"

namespace rt::app {

// True when a window can be opened (on X11: a display answers).
bool display_available();

// Under AddressSanitizer on Linux: keeps the loaded GL driver mapped until
// exit, so the leak report can name it (see tests/lsan.supp). Elsewhere nothing.
void keep_gl_driver_loaded();

// SFML's messages (sf::err()) go to stderr as before, but for the one it
// prints on every window start where the driver cannot set vertical sync
// (Xvfb, Mesa's software driver), which says nothing a user can act on.
void quiet_sfml_notes();

// A small window that shows message (an error that stopped the program
// before its render window opened) until it is closed or a key is pressed:
// started from a desktop entry, the program has no terminal for stderr.
void show_error(const std::string& message);

// Runs the window on scene (loaded from scene_path, options applied,
// prepared with used, the settings it starts from) until it is closed, or until the last pass is shown with
// --exit-when-done. It watches scene_path: when the file changes it reloads
// and restarts (keeping the orbit while the file's [camera] is unchanged); a
// file that no longer loads keeps the last good image and shows the located
// error in the window until the next save. Returns the
// process exit status; stats and seconds receive the counters and render time
// (all passes) of the last render that finished, seconds 0 when none did;
// used receives the settings last rendered with (the keys change them).
// chosen: what a budget (--time, --error) chose; while the settings are the
// chosen ones, the status strip and the title say so, the status and the
// "rendered" line give the pilots' estimate of the error at the samples
// done, and a time budget's render stops at its seconds.
struct ChosenBudget {
    std::string line;       // what was chosen and why (choice_line); empty: no budget
    double seconds = 0.0;   // --time: the render's seconds (what load and pilots left); 0: no time
    double variance = 0.0;  // the chosen method's relative variance of one sample,
    double bias2 = 0.0;     // and its squared bias, as the pilots measured them
};
int run_window(Scene& scene, const Options& options, const std::string& scene_path, RayStats& stats, double& seconds,
               SceneSettings& used, const ChosenBudget& chosen = {});

}  // namespace rt::app
