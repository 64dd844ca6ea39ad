#include "signals.h"

#include <csignal>

namespace rt::app {

namespace {

std::atomic<bool> cancel{false};
volatile std::sig_atomic_t which = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set from a signal handler");

// C linkage for the C library, internal linkage so each copy of the
// program (app/isa.h) has its own.
extern "C" {
static void on_signal(int sig) {
    which = sig;
    cancel.store(true, std::memory_order_relaxed);
}
}

}  // namespace

void install_signal_handlers() {
#ifdef _WIN32
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
#else
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;  // interrupted writes resume; the writer polls the flag between chunks
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
#endif
}

const std::atomic<bool>& cancel_flag() { return cancel; }

int cancel_signal() { return which; }

const char* cancel_signal_name() {
    switch (which) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
#ifdef SIGHUP
        case SIGHUP:
            return "SIGHUP";
#endif
        default:
            return "a signal";
    }
}

}  // namespace rt::app
