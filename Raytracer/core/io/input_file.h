#pragma once
// Input files that cannot hang the program: only a regular file is opened
// (a FIFO, socket or device named in its place is refused before any
// blocking open or read), and reads poll a cancel flag between chunks, so a
// signal stops a long parse within one chunk. Reads go through a
// std::streambuf, so a parser that takes an std::istream (tinyobjloader)
// reads through it.
#include <atomic>
#include <cstdint>
#include <streambuf>
#include <string>

#include "base/error.h"

namespace rt {

// Throws InputError at named_at (the key or line that names the file) when
// path is missing, a folder or not a regular file; what names it ("mesh":
// "no such mesh file: PATH", "the mesh file PATH is a folder").
void require_regular_file(const std::string& path, const FileLoc& named_at, const std::string& what);

// The next line of in, cut as tinyobjloader's safeGetline cuts them (at
// \n, \r or \r\n), so the OBJ and .mtl readers count lines as it does.
// False at the end.
bool next_line(std::streambuf& in, std::string& line);

class InputFile : public std::streambuf {
public:
    // Opens path (what names it in messages: "the mesh file", "the PFM file").
    // Throws InputError with the path and the reason: missing, a folder, not a
    // regular file, unreadable.
    InputFile(const std::string& path, const char* what, const std::atomic<bool>* cancel = nullptr);
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;
    ~InputFile() override;

    std::uintmax_t size() const { return size_; }  // bytes, as the file had when opened
    // Whether a read stopped because the flag was raised: the stream then
    // reads as ended, and the caller throws Cancelled.
    bool cancelled() const { return cancelled_; }
    // After reading: throws Cancelled if a read was cancelled, InputError if
    // one failed (both read as the end of the file until then).
    void check() const;
    // Reads exactly n bytes; false at the end of the file or on cancel.
    bool read(void* data, std::size_t n);

protected:
    int_type underflow() override;

private:
    std::string path_;
    const std::atomic<bool>* cancel_;
    int fd_ = -1;
    std::uintmax_t size_ = 0;
    bool cancelled_ = false;
    std::string error_;
    char buffer_[1 << 16];
};

}  // namespace rt
