#include "sextant/launcher/process_group.h"

#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <cerrno>
#include <thread>

#include "sextant/app/child_process.h"

namespace sextant::launcher {

namespace {

/// A group destroyed with children still running gives them this long after SIGTERM.
constexpr std::chrono::milliseconds kDestructorGrace{2000};
/// How often wait_all() reaps.
constexpr std::chrono::milliseconds kReapPoll{10};
/// After SIGKILL, how long terminate_all() waits for the kernel to reap.
constexpr std::chrono::milliseconds kKilledReapWait{5000};

}  // namespace

ProcessGroup::~ProcessGroup() {
  if (!running_.empty()) terminate_all(kDestructorGrace);
}

std::string scheduling_name(const Scheduling& scheduling) {
  switch (scheduling.policy) {
    case Scheduling::Policy::kBatch:
      return "batch";
    case Scheduling::Policy::kRoundRobin:
      return "rr " + std::to_string(scheduling.priority);
    case Scheduling::Policy::kNormal:
      break;
  }
  return "normal";
}

bool can_use_realtime_priority(int priority) {
  sched_param realtime{};
  realtime.sched_priority = priority;
  if (::sched_setscheduler(0, SCHED_RR, &realtime) != 0) return false;
  sched_param normal{};
  ::sched_setscheduler(0, SCHED_OTHER, &normal);
  return true;
}

pid_t ProcessGroup::spawn(const std::string& label, const std::vector<std::string>& argv,
                          const std::string& log_file, Scheduling scheduling, int inherit_fd) {
  app::ChildSetup setup;
  setup.program = argv.at(0);
  setup.argv = argv;
  setup.own_process_group = true;
  setup.die_with_parent = true;
  setup.default_signals = true;
  setup.output_file = log_file;
  setup.inherit_fd = inherit_fd;
  if (scheduling.policy == Scheduling::Policy::kRoundRobin && scheduling.priority > 0) {
    setup.sched_policy = SCHED_RR;  // not permitted: stays SCHED_OTHER
    setup.sched_priority = scheduling.priority;
  } else if (scheduling.policy == Scheduling::Policy::kBatch) {
    setup.sched_policy = SCHED_BATCH;  // permitted to every user
  }
  const pid_t pid = app::start_child(setup);
  running_.insert(pid);
  labels_.emplace_back(pid, label);
  return pid;
}

int ProcessGroup::run(const std::string& label, const std::vector<std::string>& argv) {
  const pid_t pid = spawn(label, argv);
  const int code = app::wait_child(pid);
  running_.erase(pid);
  return code;
}

std::vector<ProcessGroup::Exit> ProcessGroup::reap() {
  std::vector<Exit> exits;
  for (auto it = running_.begin(); it != running_.end();) {
    int status = 0;
    const pid_t r = ::waitpid(*it, &status, WNOHANG);
    if (r == *it || (r < 0 && errno == ECHILD)) {
      Exit e;
      e.pid = *it;
      for (const auto& [p, l] : labels_) {
        if (p == *it) e.label = l;
      }
      if (r == *it) {
        e.signaled = WIFSIGNALED(status);
        e.code = app::exit_code_of(status);
      }
      e.signaled_by_us = signaled_.count(e.pid) != 0;
      exits.push_back(e);
      exits_.push_back(e);
      it = running_.erase(it);
    } else {
      ++it;
    }
  }
  return exits;
}

void ProcessGroup::signal(pid_t pid, int signal) {
  if (!running(pid)) return;
  signaled_.insert(pid);
  ::kill(pid, signal);
}

bool ProcessGroup::wait_all(std::chrono::milliseconds grace) {
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (!running_.empty() && std::chrono::steady_clock::now() < deadline) {
    reap();
    if (!running_.empty()) std::this_thread::sleep_for(kReapPoll);
  }
  return running_.empty();
}

void ProcessGroup::terminate_all(std::chrono::milliseconds grace) {
  reap();
  for (pid_t pid : running_) {
    signaled_.insert(pid);
    ::kill(pid, SIGTERM);
  }
  if (wait_all(grace)) return;
  for (pid_t pid : running_) {
    spdlog::warn("process {} did not stop within {} ms; killing it", pid, grace.count());
    ::kill(pid, SIGKILL);
  }
  wait_all(kKilledReapWait);
}

std::vector<pid_t> ProcessGroup::spawned_pids() const {
  std::vector<pid_t> pids;
  for (const auto& [pid, label] : labels_) pids.push_back(pid);
  return pids;
}

}  // namespace sextant::launcher
