#pragma once
// Child processes (started by app::start_child) ended by pid, never by name (`sextant run` and
// `sextant campaign`).

#include <sys/types.h>

#include <chrono>
#include <set>
#include <string>
#include <vector>

namespace sextant::launcher {

/// How a child is scheduled. kBatch is SCHED_BATCH: a woken batch task does not preempt the
/// running one (the world's back-to-back sensing writes are not interrupted by each agent they
/// wake), any user may choose it. kRoundRobin is SCHED_RR at `priority` (needs root,
/// CAP_SYS_NICE or RLIMIT_RTPRIO). The child's threads inherit it.
struct Scheduling {
  enum class Policy { kNormal, kBatch, kRoundRobin };
  Policy policy = Policy::kNormal;
  int priority = 0;  // kRoundRobin only, 1..99
};

/// "normal", "batch" or "rr <priority>" (as sextant::app::process_scheduling() reads it back).
std::string scheduling_name(const Scheduling& scheduling);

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
    bool signaled_by_us = false;  // this group sent it a signal (signal(), terminate_all())
  };

  ProcessGroup() = default;
  ~ProcessGroup();  // terminates whatever still runs
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts argv[0] with argv; stdout and stderr go to `log_file` (empty: inherited), with
  /// `scheduling` (for kRoundRobin check can_use_realtime_priority() first: a child that may
  /// not just runs SCHED_OTHER). `inherit_fd` >= 0 stays open in the child (every other
  /// descriptor of ours is close-on-exec).
  pid_t spawn(const std::string& label, const std::vector<std::string>& argv,
              const std::string& log_file = "", Scheduling scheduling = {}, int inherit_fd = -1);
  /// Starts `argv` like spawn() (output inherited) and waits for it; its exit code, or
  /// 128 + signal.
  int run(const std::string& label, const std::vector<std::string>& argv);
  /// Children that ended since the last call (non-blocking).
  std::vector<Exit> reap();
  /// Every child that ended so far, in the order reaped.
  const std::vector<Exit>& exits() const { return exits_; }
  bool running(pid_t pid) const { return running_.count(pid) != 0; }
  std::vector<pid_t> running_pids() const { return {running_.begin(), running_.end()}; }
  /// Every child ever started, running or not.
  std::vector<pid_t> spawned_pids() const;
  /// Sends `signal` to one running child.
  void signal(pid_t pid, int signal);
  /// Waits until every child ended or `grace` passed; returns true if none is left.
  bool wait_all(std::chrono::milliseconds grace);
  /// SIGTERM to every child, `grace` to leave, then SIGKILL; reaps all.
  void terminate_all(std::chrono::milliseconds grace);

 private:
  std::set<pid_t> running_;
  std::set<pid_t> signaled_;  // children this group sent a signal to
  std::vector<std::pair<pid_t, std::string>> labels_;
  std::vector<Exit> exits_;
};

/// Whether this process may start children with SCHED_RR at `priority` (root, CAP_SYS_NICE
/// or RLIMIT_RTPRIO): tried on the calling thread and undone.
bool can_use_realtime_priority(int priority);

}  // namespace sextant::launcher
