// A child process for the program tests (tests only): fork/exec with stdout and stderr to files,
// waitpid with a timeout that kills the child on expiry, and a destructor that kills and reaps a
// child still running, so that no test can hang or leave a real-time process behind.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace apps_test {

struct ExitInfo {
  bool timed_out = false;  // still running at the deadline: killed (SIGKILL)
  bool exited = false;     // normal exit (exit_code valid)
  int exit_code = -1;
  int signal = 0;          // terminating signal when !exited
  std::chrono::duration<double> elapsed{0};  // from start() to reaped
  std::string describe() const {
    if (timed_out) return "timed out (killed)";
    if (exited) return "exit code " + std::to_string(exit_code);
    return "killed by signal " + std::to_string(signal);
  }
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class Process {
 public:
  using Clock = std::chrono::steady_clock;

  Process() = default;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() { kill_and_reap(); }

  // argv[0] is looked up in PATH if it has no '/'. `in_child` runs after the redirections and
  // before exec (e.g. setrlimit); it returns false to make the child exit with 126.
  bool start(const std::vector<std::string>& argv, const std::filesystem::path& out, const std::filesystem::path& err,
             const std::function<bool()>& in_child = {}) {
    out_ = out;
    err_ = err;
    // No stale output of an earlier run with the same names (wait_for_stderr would match it).
    std::error_code ec;
    std::filesystem::remove(out, ec);
    std::filesystem::remove(err, ec);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    start_ = Clock::now();
    pid_ = ::fork();
    if (pid_ < 0) return false;
    if (pid_ == 0) {
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int n = ::open("/dev/null", O_RDONLY);
      if (o < 0 || e < 0 || n < 0) ::_exit(127);
      ::dup2(n, 0);
      ::dup2(o, 1);
      ::dup2(e, 2);
      ::setpgid(0, 0);  // its own group: a kill reaches `ip netns exec`'s child too
      if (in_child && !in_child()) ::_exit(126);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);
    return true;
  }

  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0) return false;
    return !reap(WNOHANG);
  }
  void signal(int sig) {
    if (pid_ > 0 && !reaped_) ::kill(pid_, sig);
  }

  // Waits up to `timeout` for the child to end; on expiry kills it (SIGKILL) and reports timed_out.
  ExitInfo wait_for(std::chrono::duration<double> timeout) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
    while (!reaped_ && pid_ > 0) {
      if (reap(WNOHANG)) break;
      if (Clock::now() >= deadline) {
        ::kill(-pid_, SIGKILL);
        ::kill(pid_, SIGKILL);
        reap(0);
        info_.timed_out = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return info_;
  }

  std::string out() const { return read_file(out_); }
  std::string err() const { return read_file(err_); }

 private:
  bool reap(int flags) {
    if (reaped_) return true;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, flags);
    if (r != pid_) return false;
    reaped_ = true;
    info_.elapsed = Clock::now() - start_;
    if (WIFEXITED(status)) {
      info_.exited = true;
      info_.exit_code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      info_.signal = WTERMSIG(status);
    }
    return true;
  }
  void kill_and_reap() {
    if (pid_ > 0 && !reaped_) {
      ::kill(-pid_, SIGKILL);
      ::kill(pid_, SIGKILL);
      reap(0);
    }
  }

  pid_t pid_ = -1;
  bool reaped_ = false;
  ExitInfo info_;
  Clock::time_point start_;
  std::filesystem::path out_, err_;
};

// Runs one program to its end (killed after `timeout`), output to files in `dir` named `name`.
struct RunResult {
  ExitInfo exit;
  std::string out, err;
};
inline RunResult run_program(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                             const std::string& name, std::chrono::duration<double> timeout,
                             const std::function<bool()>& in_child = {}) {
  Process p;
  RunResult r;
  if (!p.start(argv, dir / (name + ".out"), dir / (name + ".err"), in_child)) return r;
  r.exit = p.wait_for(timeout);
  r.out = p.out();
  r.err = p.err();
  return r;
}

}  // namespace apps_test
