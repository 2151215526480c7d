#pragma once
// Running the grains binary from a test: an argument vector (no shell), stdout and stderr into a
// log file, the exit status back (128 + signal when it was killed).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

// Test helpers, outside the project's namespace.
namespace test_support {

// binary args... with the file actions `set` adds, waited for: the raw wait status (-1: not
// started).
inline int spawn_and_wait(const std::string& binary, const std::vector<std::string>& args,
                          const std::function<void(posix_spawn_file_actions_t&)>& set) {
    std::vector<std::string> argv_s = {binary};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_s)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    set(fa);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status = 0;
    waitpid(pid, &status, 0);
    return status;
}

inline int run_binary(const std::string& binary, const std::vector<std::string>& args,
                      const std::filesystem::path& log) {
    const int status = spawn_and_wait(binary, args, [&](posix_spawn_file_actions_t& fa) {
        posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_adddup2(&fa, 1, 2);
    });
    if (status < 0)
        return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// A whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

#ifdef GRAINS_BINARY
// The grains under test: GRAINS_TEST_BINARY=/path/to/grains names another build (an older one,
// to see a test fail), else this build's.
inline std::string grains_binary() {
    const char* other = std::getenv("GRAINS_TEST_BINARY");
    return other && *other ? other : GRAINS_BINARY;
}

// execv's argument vector over `args` (which must outlive it).
inline std::vector<char*> argv_of(std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    return argv;
}

struct TimedRun {
    int rc = -1; // the exit status, 128 + signal when killed
    std::string log;
    bool timed_out = false;
};

// grains ARGS with stdout and stderr into `log`, killed after `seconds` (timed_out), with an
// address-space limit when `address_space` > 0 (a run that reads without end fails fast).
inline TimedRun run_grains_timed(const std::vector<std::string>& args,
                                 const std::filesystem::path& log, double seconds,
                                 std::size_t address_space = 0) {
    std::vector<std::string> argv_s = {grains_binary()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv = argv_of(argv_s);
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::dup2(fd, 2);
        }
        if (address_space > 0) {
            const rlimit as{address_space, address_space};
            ::setrlimit(RLIMIT_AS, &as);
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    TimedRun r;
    int status = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (::waitpid(pid, &status, WNOHANG) != pid) {
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
            seconds) {
            r.timed_out = true;
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.log = slurp(log);
    return r;
}

// grains ARGS in the background, output to /dev/null: its PID, for a test that ends it.
inline pid_t start_grains(const std::vector<std::string>& args) {
    std::vector<std::string> argv_s = {grains_binary()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv = argv_of(argv_s);
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}
#endif

} // namespace test_support
