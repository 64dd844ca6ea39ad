// Whether a window can be opened. Apart from window.cpp: X11's headers define
// macros (None, Bool, ...) that clash with ordinary names.
#include <cstdlib>

#include "window.h"

#if defined(__unix__) && !defined(__APPLE__)
#include <X11/Xlib.h>
#endif

namespace rt::app {

bool display_available() {
#if defined(__unix__) && !defined(__APPLE__)
    const char* d = std::getenv("DISPLAY");
    if (!d || !*d) return false;
    // SFML aborts when it cannot open the display; ask X11 first. SFML calls
    // XInitThreads, which must precede every other Xlib call, so we call it first.
    XInitThreads();
    // The connection stays open for the life of the process: were we the X
    // server's only client, closing it would make the server reset, and
    // SFML's own connection, opened right after, would race that reset and
    // fail (seen under Xvfb).
    static Display* x = XOpenDisplay(nullptr);
    return x != nullptr;
#else
    return true;
#endif
}

}  // namespace rt::app
