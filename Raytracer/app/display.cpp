// Whether a window can be opened. Apart from window.cpp: X11's headers define
// macros (None, Bool, ...) that clash with ordinary names.
#include <cstdlib>
#include <iostream>
#include <streambuf>
#include <string>

#include <SFML/System/Err.hpp>

#include "window.h"

#if defined(__unix__) && !defined(__APPLE__)
#include <X11/Xlib.h>
#include <dlfcn.h>
#include <link.h>

#include <cstring>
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

void keep_gl_driver_loaded() {
#if defined(__linux__) && defined(__SANITIZE_ADDRESS__)
    // Mesa's driver (dri/*_dri.so, loaded through libGLX_mesa) keeps a few
    // hundred bytes to the end. The driver is unloaded before the leak check
    // runs, so its frames cannot be named and no narrow suppression matches;
    // marked RTLD_NODELETE it stays mapped, and tests/lsan.supp names it.
    // Called when the window exists and again before it closes, for what the
    // driver loads on its first frames.
    dl_iterate_phdr(
        [](dl_phdr_info* info, std::size_t, void*) {
            const char* name = info->dlpi_name;
            // Mesa's driver and what it loads (its LLVM, gallium and glapi).
            if (name &&
                (std::strstr(name, "_dri.so") || std::strstr(name, "libGLX_mesa") || std::strstr(name, "libgallium") ||
                 std::strstr(name, "libLLVM") || std::strstr(name, "libglapi")))
                dlopen(name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);  // adds the flag; the handle is not needed
            return 0;
        },
        nullptr);
#endif
}

namespace {

// Forwards whole lines to stderr, but for the ones it drops.
class DropLines final : public std::streambuf {
protected:
    int overflow(int c) override {
        if (c == traits_type::eof()) return 0;
        line_ += char(c);
        if (c == '\n') flush_line();
        return c;
    }
    int sync() override {
        if (!line_.empty() && line_.back() == '\n') flush_line();
        return 0;
    }

private:
    void flush_line() {
        if (line_ != "Setting vertical sync not supported\n") std::cerr << line_ << std::flush;
        line_.clear();
    }
    std::string line_;
};

}  // namespace

void quiet_sfml_notes() {
    static DropLines filter;
    sf::err().rdbuf(&filter);
}

}  // namespace rt::app
