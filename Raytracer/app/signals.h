#pragma once
// SIGINT, SIGTERM and SIGHUP (where the platform has it) raise one cancel
// flag, which the renderer polls per row, prepare() per batch and file writers
// per chunk; nothing else happens in the handler. The program then removes its
// temporary file and exits with 128 + the signal's number, as a shell expects.
#include <atomic>

namespace rt::app {

void install_signal_handlers();

// Raised by the first of those signals.
const std::atomic<bool>& cancel_flag();

// The signal that raised the flag, 0 before any.
int cancel_signal();

// 128 + cancel_signal(): the exit status of a cancelled run.
inline int cancelled_status() { return 128 + cancel_signal(); }

// The signal's name for messages ("SIGTERM").
const char* cancel_signal_name();

}  // namespace rt::app
