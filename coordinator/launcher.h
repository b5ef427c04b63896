#pragma once
// Process supervision for `sextant run`: child processes started by fork/exec and ended by
// pid (never by name), and the Fast DDS shared-memory files a run leaves in /dev/shm.

#include <sys/types.h>

#include <chrono>
#include <set>
#include <string>
#include <vector>

namespace sextant::cli {

/// Path of `name` next to the running executable (or in $SEXTANT_BIN_DIR when set).
/// Throws std::runtime_error naming the places looked at when it is not found.
std::string sibling_executable(const std::string& name);

/// Children of this process. Each child gets its own process group (a terminal's Ctrl-C
/// reaches the launcher only, which then stops the run in order) and PR_SET_PDEATHSIG, so
/// that even a launcher killed with SIGKILL leaves no orphan behind.
class ProcessGroup {
 public:
  struct Exit {
    pid_t pid = 0;
    std::string label;
    int code = 0;    // exit code, or 128 + signal
    bool signaled = false;
  };

  ProcessGroup() = default;
  ~ProcessGroup();  // terminates whatever still runs
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts argv[0] with argv; stdout and stderr go to `log_file` (empty: inherited).
  pid_t spawn(const std::string& label, const std::vector<std::string>& argv,
              const std::string& log_file = "");
  /// Children that ended since the last call (non-blocking).
  std::vector<Exit> reap();
  bool running(pid_t pid) const { return running_.count(pid) != 0; }
  std::vector<pid_t> running_pids() const { return {running_.begin(), running_.end()}; }
  /// Sends `signal` to one running child.
  void signal(pid_t pid, int signal) const;
  /// Waits until every child ended or `grace` passed; returns true if none is left.
  bool wait_all(std::chrono::milliseconds grace);
  /// SIGTERM to every child, `grace` to leave, then SIGKILL; reaps all.
  void terminate_all(std::chrono::milliseconds grace);

 private:
  std::set<pid_t> running_;
  std::vector<std::pair<pid_t, std::string>> labels_;
};

/// Fast DDS SHM files (/dev/shm) of one run. Created before the run's processes start, it
/// notes what exists; clean() (after every process of the run ended) removes the files the run
/// left behind: the port files of the run's domain and the segments created meanwhile, each
/// only when no live process holds its lock (as `fastdds shm clean` decides), so concurrent
/// runs on other domains are not touched.
class ShmJanitor {
 public:
  explicit ShmJanitor(int domain, std::string directory = "/dev/shm");
  std::vector<std::string> clean() const;

 private:
  bool is_port_of_domain(const std::string& name) const;
  int domain_;
  std::string directory_;
  std::set<std::string> before_;
};

}  // namespace sextant::cli
