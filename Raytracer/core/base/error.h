#pragma once
// The one exception type for bad input (scene files, command-line values,
// files that cannot be written). It carries where the problem is; the
// program's edge catches it, prints what() and exits non-zero. Internal
// invariants use RT_CHECK (check.h) instead.
#include <stdexcept>
#include <string>

namespace rt {

struct FileLoc {
    std::string file;  // path as given, or "<command line>", "<string>"
    int line = 0;      // 1-based; 0 when the whole file is meant (e.g. it cannot be opened)
    int column = 0;    // 1-based; 0 when unknown
};

// Input that loads but may not render as meant (a statement not read, a
// value clamped): said on stderr by the program's edge, where and what.
struct Warning {
    FileLoc at;
    std::string message;
    std::string text() const;  // "file:line:column: warning: message", as InputError's what()
};

class InputError : public std::runtime_error {
public:
    InputError(FileLoc loc, const std::string& message);

    const FileLoc& loc() const { return loc_; }
    const std::string& message() const { return message_; }  // without the location prefix

private:
    FileLoc loc_;
    std::string message_;
};

// Thrown by work that cannot return a partial result (a file write) when the
// caller's cancel flag is raised: the program's edge turns it into the exit
// status of the signal that raised the flag.
class Cancelled : public std::exception {
public:
    const char* what() const noexcept override { return "cancelled"; }
};

}  // namespace rt
