#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <thread>

#include "sextant/launcher/process_group.h"

namespace sextant::launcher {

namespace fs = std::filesystem;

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
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    if (inherit_fd >= 0) ::fcntl(inherit_fd, F_SETFD, 0);  // keep it across exec
    if (!log_file.empty()) {
      const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
    }
    if (scheduling.policy == Scheduling::Policy::kRoundRobin && scheduling.priority > 0) {
      sched_param realtime{};
      realtime.sched_priority = scheduling.priority;
      ::sched_setscheduler(0, SCHED_RR, &realtime);  // not permitted: stays SCHED_OTHER
    } else if (scheduling.policy == Scheduling::Policy::kBatch) {
      sched_param batch{};
      ::sched_setscheduler(0, SCHED_BATCH, &batch);  // permitted to every user
    }
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent: no race with the child's own call
  running_.insert(pid);
  labels_.emplace_back(pid, label);
  return pid;
}

int ProcessGroup::run(const std::string& label, const std::vector<std::string>& argv) {
  const pid_t pid = spawn(label, argv);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  running_.erase(pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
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
      if (r == *it && WIFSIGNALED(status)) {
        e.signaled = true;
        e.code = 128 + WTERMSIG(status);
      } else if (r == *it) {
        e.code = WEXITSTATUS(status);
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
