#pragma once
// Output files that appear whole or not at all. Bytes go to a temporary file
// in the target's folder (a short fixed-length name, ".rt" + 8 hex digits +
// ".tmp", so every legal target name works); commit() flushes it to disk and
// renames it over the target. Every write, flush, close and rename is
// checked: on any failure, or when the cancel flag is raised, the temporary
// file is removed, the old target is kept, and the error names the reason.
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <string>

namespace rt {

class AtomicFile {
public:
    // Creates the temporary file. Throws InputError naming target and why not.
    explicit AtomicFile(const std::string& target, const std::atomic<bool>* cancel = nullptr);
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    ~AtomicFile();  // unless committed: closes and removes the temporary file

    // Writes all n bytes, polling the cancel flag between chunks. Throws
    // InputError on a failed write, Cancelled when the flag is raised.
    void write(const void* data, std::size_t n);
    // Flushes to disk, closes and renames over the target. Throws as write().
    void commit();

    const std::filesystem::path& temp_path() const { return temp_; }

private:
    [[noreturn]] void fail(const std::string& what, int err);
    void close_fd();

    std::string target_;
    std::filesystem::path temp_;
    const std::atomic<bool>* cancel_;
    int fd_ = -1;
    bool committed_ = false;
};

// Before a long render: can target be written? Refuses a folder, a path under
// a missing folder or under a file, and creates and removes a temporary file
// beside it (and the target itself when it does not exist yet, which checks
// its name). Throws InputError with the reason (the system's, for a refusal).
void check_writable(const std::string& target);

}  // namespace rt
