#include "io/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#ifdef _WIN32
#include <io.h>
#else
#include <unistd.h>
#endif

#include "base/error.h"

namespace rt {

namespace {
// "the mesh file" -> "mesh file", for "no such mesh file".
std::string noun(const char* what) { return std::strncmp(what, "the ", 4) == 0 ? what + 4 : what; }
}  // namespace

bool next_line(std::streambuf& in, std::string& line) {
    line.clear();
    for (;;) {
        const int c = in.sbumpc();
        if (c == '\n') return true;
        if (c == '\r') {
            if (in.sgetc() == '\n') in.sbumpc();
            return true;
        }
        if (c == std::char_traits<char>::eof()) return !line.empty();
        line += char(c);
    }
}

void require_regular_file(const std::string& path, const FileLoc& named_at, const std::string& what) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) throw InputError(named_at, "no such " + what + " file: " + path);
    if (fs::is_directory(st)) throw InputError(named_at, "the " + what + " file " + path + " is a folder");
    if (!fs::is_regular_file(st))
        throw InputError(named_at, "the " + what + " file " + path + " is not a regular file");
}

InputFile::InputFile(const std::string& path, const char* what, const std::atomic<bool>* cancel)
    : path_(path), cancel_(cancel) {
#ifdef _WIN32
    struct _stat64 st {};
    if (::_stat64(path.c_str(), &st) != 0)
        throw InputError({path}, errno == ENOENT ? "no such " + noun(what)
                                                 : std::string("cannot read ") + what + ": " + std::strerror(errno));
    if ((st.st_mode & _S_IFMT) == _S_IFDIR) throw InputError({path}, std::string(what) + " is a folder");
    if ((st.st_mode & _S_IFMT) != _S_IFREG)
        throw InputError({path}, std::string(what) + " is not a regular file (a FIFO, socket or device)");
    fd_ = ::_open(path.c_str(), _O_RDONLY | _O_BINARY);
    if (fd_ < 0) throw InputError({path}, std::string("cannot read ") + what + ": " + std::strerror(errno));
    size_ = std::uintmax_t(st.st_size);
#else
    // O_NONBLOCK: opening a FIFO for reading would wait for a writer (and
    // SA_RESTART restarts the wait after a signal); a device may block too.
    // Opened without blocking, fstat then refuses anything but a regular file.
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
        const int e = errno;
        if (e == ENOENT) throw InputError({path}, "no such " + noun(what));
        if (e == EISDIR) throw InputError({path}, std::string(what) + " is a folder");
        throw InputError({path}, std::string("cannot read ") + what + ": " + std::strerror(e));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
        const bool dir = S_ISDIR(st.st_mode);
        ::close(fd_);
        fd_ = -1;
        throw InputError(
            {path}, std::string(what) + (dir ? " is a folder" : " is not a regular file (a FIFO, socket or device)"));
    }
    size_ = std::uintmax_t(st.st_size);
#endif
    setg(buffer_, buffer_, buffer_);
}

InputFile::~InputFile() {
#ifdef _WIN32
    if (fd_ >= 0) ::_close(fd_);
#else
    if (fd_ >= 0) ::close(fd_);
#endif
}

InputFile::int_type InputFile::underflow() {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (cancelled_ || (cancel_ && cancel_->load(std::memory_order_relaxed))) {
        cancelled_ = true;
        return traits_type::eof();
    }
    for (;;) {
#ifdef _WIN32
        const int n = ::_read(fd_, buffer_, unsigned(sizeof buffer_));
#else
        const ssize_t n = ::read(fd_, buffer_, sizeof buffer_);
#endif
        if (n < 0 && errno == EINTR) {
            if (cancel_ && cancel_->load(std::memory_order_relaxed)) {
                cancelled_ = true;
                return traits_type::eof();
            }
            continue;
        }
        if (n < 0) {  // not thrown: a parser reading through an istream would swallow it
            error_ = std::string("cannot read: ") + std::strerror(errno);
            return traits_type::eof();
        }
        if (n == 0) return traits_type::eof();
        setg(buffer_, buffer_, buffer_ + n);
        return traits_type::to_int_type(*gptr());
    }
}

void InputFile::check() const {
    if (cancelled_) throw Cancelled();
    if (!error_.empty()) throw InputError({path_}, error_);
}

bool InputFile::read(void* data, std::size_t n) {
    char* out = static_cast<char*>(data);
    while (n > 0) {
        if (gptr() == egptr() && traits_type::eq_int_type(underflow(), traits_type::eof())) return false;
        const std::size_t k = std::min(n, std::size_t(egptr() - gptr()));
        std::memcpy(out, gptr(), k);
        gbump(int(k));
        out += k;
        n -= k;
    }
    return true;
}

}  // namespace rt
