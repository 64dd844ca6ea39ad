#pragma once
// The program under test run as a process: its exit status and output, or
// started in the background to be signalled, with waits that guard against
// hangs (a deadline, never a fixed sleep).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#ifndef _WIN32
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#endif

#include "helpers.h"

namespace rt::test {

namespace fs = std::filesystem;

struct Result {
    int status;
    std::string out, err;
};

inline fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() /
                       ("rt_app_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// The program under test: this build's, or RT_APP's (to run these tests
// against another build, an older one included).
inline std::string app_path() {
    const char* e = std::getenv("RT_APP");
    return e && *e ? e : RT_APP_PATH;
}

inline Result run(const std::string& args, const fs::path& dir, const std::string& prefix = "") {
    const std::string cmd = prefix + "\"" + app_path() + "\" " + args + " >\"" + (dir / "out.txt").string() +
                            "\" 2>\"" + (dir / "err.txt").string() + "\"";
    const int rc = std::system(cmd.c_str());
#ifdef _WIN32
    const int status = rc;
#else
    const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
#endif
    return {status, read_text(dir / "out.txt"), read_text(dir / "err.txt")};
}

#ifndef _WIN32

// The program started in the background with stderr to a file; its pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& dir) {
    const pid_t pid = fork();
    if (pid == 0) {
        if (chdir(dir.c_str()) != 0) _exit(126);
        const int err = open((dir / "err.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int out = open((dir / "out.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(err, 2);
        dup2(out, 1);
        std::vector<char*> argv;
        const std::string app = app_path();
        argv.push_back(const_cast<char*>(app.c_str()));
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(app.c_str(), argv.data());
        _exit(127);
    }
    return pid;
}

// Waits until ready() or the deadline (a guard against hangs, not a timing).
inline bool wait_for(const std::function<bool()>& ready, double seconds = 60.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (ready()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
}

// The exit status as a shell reports it (128 + signal when killed by one); -1 on a hang.
inline int wait_exit(pid_t pid, bool& by_signal) {
    int status = 0;
    if (!wait_for([&] { return waitpid(pid, &status, WNOHANG) == pid; })) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        return -1;
    }
    by_signal = WIFSIGNALED(status);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

#endif

}  // namespace rt::test
