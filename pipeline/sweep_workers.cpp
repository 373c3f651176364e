#include "pipeline/sweep_workers.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <map>

#include "core/errors.hpp"

extern char** environ;

namespace bedwave::pipeline {

namespace {

volatile std::sig_atomic_t g_signal = 0;

// The first signal asks for a clean stop; a second one ends the process at once (the default
// action), e.g. when a long two-fluid point would otherwise run to its end.
extern "C" void on_sweep_signal(int sig) {
    if (g_signal != 0) {
        std::signal(sig, SIG_DFL);
        std::raise(sig);
        return;
    }
    g_signal = sig;
}

struct Running {
    std::size_t task;
    int slot;
    std::chrono::steady_clock::time_point start;
};

pid_t spawn(const std::vector<std::string>& argv) {
    std::vector<char*> c;
    c.reserve(argv.size() + 1);
    for (const auto& a : argv) c.push_back(const_cast<char*>(a.c_str()));
    c.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, c[0], nullptr, nullptr, c.data(), environ);
    if (rc != 0) {
        throw RunError("cannot start worker " + argv[0] + ": " + std::strerror(rc));
    }
    return pid;
}

int decode_wait_status(int st) {
    if (WIFEXITED(st)) return WEXITSTATUS(st);
    if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
    return 255;
}

}  // namespace

std::vector<std::string> worker_argv(const RunOptions& opt, const std::string& out_dir) {
    std::vector<std::string> a;
    std::string exe = opt.worker.exe;
    if (exe.empty()) {
        std::error_code ec;
        exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
        if (ec || exe.empty()) exe = "/proc/self/exe";
    }
    a.push_back(exe);
    // Workers never print progress: K interleaved progress lines would be noise.
    // --jobs 1: a worker runs its piece itself (it never starts workers of its own).
    a.insert(a.end(), {"-q", "run", opt.worker.scene_path, "--out", out_dir, "--jobs", "1"});
    for (const auto& s : opt.worker.sets) a.insert(a.end(), {"--set", s});
    if (opt.resume) a.push_back("--resume");
    return a;
}

StopGuard::StopGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_sweep_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR, so the pool sees the stop at once
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
}

StopGuard::~StopGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
}

int StopGuard::signal_received() {
    return g_signal;
}
void StopGuard::note(int sig) {
    g_signal = sig;
}

std::size_t run_worker_pool(const std::vector<std::string>& common_argv,
                            const std::vector<std::vector<std::string>>& tasks, int jobs,
                            const std::function<void(const WorkerExit&)>& on_exit) {
    if (jobs < 1) jobs = 1;
    std::map<pid_t, Running> running;
    std::vector<bool> slot_busy(static_cast<std::size_t>(jobs), false);
    std::size_t next = 0;
    std::string spawn_error;
    bool forwarded = false;
    while (next < tasks.size() || !running.empty()) {
        if (const int sig = g_signal; sig != 0) {
            if (!forwarded) {  // once: a DEM worker stops at its next step either way
                for (const auto& [pid, r] : running) kill(pid, sig);
                forwarded = true;
            }
            if (running.empty()) break;
        }
        while (g_signal == 0 && spawn_error.empty() && next < tasks.size() &&
               running.size() < static_cast<std::size_t>(jobs)) {
            int slot = 0;
            while (slot_busy[static_cast<std::size_t>(slot)]) ++slot;
            std::vector<std::string> argv = common_argv;
            argv.insert(argv.end(), tasks[next].begin(), tasks[next].end());
            try {
                const pid_t pid = spawn(argv);
                running[pid] = {next, slot, std::chrono::steady_clock::now()};
                slot_busy[static_cast<std::size_t>(slot)] = true;
                ++next;
            } catch (const RunError& e) {
                spawn_error = e.what();  // stop starting, but reap the running ones first
            }
        }
        if (running.empty()) break;
        int st = 0;
        const pid_t pid = waitpid(-1, &st, 0);
        if (pid < 0) {
            if (errno == EINTR) continue;
            throw RunError(std::string("waitpid: ") + std::strerror(errno));
        }
        const auto it = running.find(pid);
        if (it == running.end()) continue;  // not one of ours
        WorkerExit ex;
        ex.task = it->second.task;
        ex.slot = it->second.slot;
        ex.status = decode_wait_status(st);
        ex.wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.start)
                .count();
        slot_busy[static_cast<std::size_t>(ex.slot)] = false;
        running.erase(it);
        on_exit(ex);
    }
    if (!spawn_error.empty()) throw RunError(spawn_error);
    return tasks.size() - next;
}

std::string describe_exit_status(int status) {
    if (status > 128 && status < 128 + 65) {
        const int sig = status - 128;
        return "killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
    }
    return "exit code " + std::to_string(status);
}

}  // namespace bedwave::pipeline
