#include "io/atomic_file.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#ifdef _WIN32
#include <fcntl.h>
#include <io.h>
#include <share.h>
#include <sys/stat.h>
#else
#include <fcntl.h>
#include <unistd.h>
#endif

#include "base/error.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

std::string reason(int err) { return std::strerror(err); }

// open(O_CREAT | O_EXCL) with the permissions an ordinary new file gets (0666
// less the umask). Returns -1 and sets errno on failure.
int open_new(const fs::path& p) {
#ifdef _WIN32
    int fd = -1;
    errno = _wsopen_s(&fd, p.c_str(), _O_WRONLY | _O_CREAT | _O_EXCL | _O_BINARY, _SH_DENYNO, _S_IREAD | _S_IWRITE);
    return fd;
#else
    return ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
#endif
}

long long write_some(int fd, const char* p, std::size_t n) {
#ifdef _WIN32
    return _write(fd, p, unsigned(std::min<std::size_t>(n, 1u << 30)));
#else
    return ::write(fd, p, n);
#endif
}

int flush_to_disk(int fd) {
#ifdef _WIN32
    return _commit(fd);
#else
    return ::fsync(fd);
#endif
}

int close_file(int fd) {
#ifdef _WIN32
    return _close(fd);
#else
    return ::close(fd);
#endif
}

fs::path folder_of(const std::string& target) {
    const fs::path parent = fs::path(target).parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

// A new temporary file in folder; its name in out. Returns the descriptor or -1 (errno set).
int create_temp(const fs::path& folder, fs::path& out) {
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    for (int attempt = 0; attempt < 64; ++attempt) {
        char name[24];
        std::snprintf(name, sizeof name, ".rt%08x.tmp", rd() ^ (counter++ * 0x9e3779b9u));
        out = folder / name;
        const int fd = open_new(out);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1;
}

}  // namespace

AtomicFile::AtomicFile(const std::string& target, const std::atomic<bool>* cancel) : target_(target), cancel_(cancel) {
    const fs::path folder = folder_of(target);
    fd_ = create_temp(folder, temp_);
    if (fd_ < 0) {
        const int err = errno;
        std::error_code ec;
        // Linux's /proc and /sys answer ENOENT for a new name in a folder that exists.
        if (err == ENOENT && fs::is_directory(folder, ec))
            throw InputError({target_},
                             "cannot create a file in " + folder.string() + ": the folder does not accept new files");
        throw InputError({target_}, "cannot create a file in " + folder.string() + ": " + reason(err));
    }
}

AtomicFile::~AtomicFile() {
    if (committed_) return;
    close_fd();
    std::error_code ec;
    fs::remove(temp_, ec);
}

void AtomicFile::close_fd() {
    if (fd_ >= 0) close_file(fd_);
    fd_ = -1;
}

void AtomicFile::fail(const std::string& what, int err) {
    close_fd();
    std::error_code ec;
    fs::remove(temp_, ec);
    throw InputError({target_}, what + ": " + reason(err) + " (the file was left as it was)");
}

void AtomicFile::write(const void* data, std::size_t n) {
    constexpr std::size_t chunk = std::size_t(1) << 20;
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled();
        const long long w = write_some(fd_, p, std::min(n, chunk));
        if (w < 0) {
            if (errno == EINTR) continue;
            fail("cannot write the file", errno);
        }
        if (w == 0) fail("cannot write the file", ENOSPC);
        p += w;
        n -= std::size_t(w);
    }
}

void AtomicFile::commit() {
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled();
    if (flush_to_disk(fd_) != 0) fail("cannot flush the file to disk", errno);
    const int fd = fd_;
    fd_ = -1;
    if (close_file(fd) != 0) fail("cannot close the file", errno);
    std::error_code ec;
    fs::rename(temp_, target_, ec);
    if (ec) fail("cannot rename the finished file over it", ec.value());
    committed_ = true;
}

void check_writable(const std::string& target) {
    std::error_code ec;
    const fs::path t(target);
    if (fs::is_directory(t, ec)) throw InputError({target}, "is a folder, not a file");
    const fs::path folder = folder_of(target);
    const fs::file_status st = fs::status(folder, ec);
    if (!fs::exists(st)) {
        // The nearest ancestor that exists says why: a missing folder, or a file where a folder should be.
        for (fs::path p = folder.parent_path(); !p.empty(); p = p.parent_path()) {
            const fs::file_status s = fs::status(p, ec);
            if (fs::exists(s)) {
                if (!fs::is_directory(s)) throw InputError({target}, p.string() + " is a file, not a folder");
                break;
            }
            if (p == p.parent_path()) break;
        }
        throw InputError({target},
                         "the folder " + fs::absolute(folder, ec).lexically_normal().string() + " does not exist");
    }
    if (!fs::is_directory(st)) throw InputError({target}, folder.string() + " is a file, not a folder");
    { AtomicFile probe(target); }  // creates and removes the temporary file
    if (!fs::exists(fs::symlink_status(t, ec))) {
        const int fd = open_new(t);
        if (fd < 0) throw InputError({target}, "cannot create the file: " + reason(errno));
        close_file(fd);
        fs::remove(t, ec);
    }
}

}  // namespace rt
