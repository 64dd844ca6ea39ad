#include "base/error.h"

namespace rt {

namespace {
std::string format(const FileLoc& loc, const char* kind, const std::string& message) {
    std::string s = loc.file;
    if (loc.line > 0) {
        s += ':' + std::to_string(loc.line);
        if (loc.column > 0) s += ':' + std::to_string(loc.column);
    }
    return s + ": " + kind + ": " + message;
}
}  // namespace

InputError::InputError(FileLoc loc, const std::string& message)
    : std::runtime_error(format(loc, "error", message)), loc_(std::move(loc)), message_(message) {}

std::string Warning::text() const { return format(at, "warning", message); }

}  // namespace rt
