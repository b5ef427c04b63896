// Process supervision for `sextant run` (launcher.h). Named cmd_* so that it is globbed into
// the CLI library like cmd_common.cpp.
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

#include "launcher.h"

namespace sextant::cli {

namespace fs = std::filesystem;

std::string sibling_executable(const std::string& name) {
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("SEXTANT_BIN_DIR"); dir != nullptr && *dir != '\0') {
    candidates.push_back(fs::path(dir) / name);
  }
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    candidates.push_back(self.parent_path() / name);
    candidates.push_back(self.parent_path().parent_path() / "agent" / name);  // build tree
  }
  std::string looked;
  for (const fs::path& p : candidates) {
    if (::access(p.c_str(), X_OK) == 0) return p.string();
    looked += (looked.empty() ? "" : ", ") + p.string();
  }
  throw std::runtime_error(name + " not found (looked at: " + looked +
                           "); build it or set SEXTANT_BIN_DIR");
}

ProcessGroup::~ProcessGroup() {
  if (!running_.empty()) terminate_all(std::chrono::milliseconds(2000));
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
                          const std::string& log_file, Scheduling scheduling) {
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
      exits.push_back(e);
      it = running_.erase(it);
    } else {
      ++it;
    }
  }
  return exits;
}

void ProcessGroup::signal(pid_t pid, int signal) const {
  if (running(pid)) ::kill(pid, signal);
}

bool ProcessGroup::wait_all(std::chrono::milliseconds grace) {
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (!running_.empty() && std::chrono::steady_clock::now() < deadline) {
    reap();
    if (!running_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return running_.empty();
}

void ProcessGroup::terminate_all(std::chrono::milliseconds grace) {
  reap();
  for (pid_t pid : running_) ::kill(pid, SIGTERM);
  if (wait_all(grace)) return;
  for (pid_t pid : running_) {
    spdlog::warn("process {} did not stop within {} ms; killing it", pid, grace.count());
    ::kill(pid, SIGKILL);
  }
  wait_all(std::chrono::milliseconds(5000));
}

namespace {

/// A Fast DDS lock file is held (flock) by every live process that uses its segment or port.
bool lock_held(const fs::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!held) ::flock(fd, LOCK_UN);
  ::close(fd);
  return held;
}

std::set<std::string> list(const std::string& directory) {
  std::set<std::string> names;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(directory, error)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

}  // namespace

ShmJanitor::ShmJanitor(int domain, std::string directory)
    : domain_(domain), directory_(std::move(directory)), before_(list(directory_)) {}

bool ShmJanitor::is_port_of_domain(const std::string& name) const {
  // SHM ports use the RTPS port numbers: 7400 + 250 domain + offsets (Fast DDS defaults).
  static const std::regex port(R"(^(?:sem\.)?fastrtps_port(\d+)(?:_el|_sl|_mutex)?$)");
  std::smatch m;
  if (!std::regex_match(name, m, port)) return false;
  const long number = std::stol(m[1].str());
  const long base = 7400 + 250L * domain_;
  return number >= base && number < base + 250;
}

long ShmJanitor::datasharing_pid_bits(const std::string& name) {
  static const std::regex pool(
      R"(^fast_datasharing_(?:[0-9a-f]{2}\.){4}([0-9a-f]{2})\.([0-9a-f]{2})\.(?:[0-9a-f]{2}\.){5})"
      R"([0-9a-f]{2}_[0-9a-f.]+$)");
  std::smatch m;
  if (!std::regex_match(name, m, pool)) return -1;
  return std::stol(m[1].str(), nullptr, 16) | (std::stol(m[2].str(), nullptr, 16) << 8);
}

std::vector<pid_t> ProcessGroup::spawned_pids() const {
  std::vector<pid_t> pids;
  for (const auto& [pid, label] : labels_) pids.push_back(pid);
  return pids;
}

std::vector<std::string> ShmJanitor::clean(const std::vector<pid_t>& pids) const {
  std::set<long> pid_bits;
  for (pid_t pid : pids) pid_bits.insert(static_cast<long>(pid) & 0xFFFF);
  static const std::regex segment(R"(^fastrtps_[0-9a-f]{16}(_el)?$)");
  static const std::regex port_number(R"(fastrtps_port(\d+))");
  std::vector<std::string> removed;
  const fs::path dir(directory_);
  auto remove = [&](const std::string& name) {
    std::error_code error;
    if (fs::remove(dir / name, error)) removed.push_back(name);
  };
  for (const std::string& name : list(directory_)) {
    if (is_port_of_domain(name)) {
      std::smatch m;
      std::regex_search(name, m, port_number);
      const std::string base = "fastrtps_port" + m[1].str();
      if (!lock_held(dir / (base + "_el")) && !lock_held(dir / (base + "_sl"))) remove(name);
    } else if (before_.count(name) == 0 && std::regex_match(name, segment)) {
      const std::string base = name.substr(0, 25);  // fastrtps_ + 16 hex digits
      if (!lock_held(dir / (base + "_el"))) remove(name);
    } else if (before_.count(name) == 0 && pid_bits.count(datasharing_pid_bits(name)) != 0) {
      remove(name);  // a pool of a writer of this run (all of them have ended)
    }
  }
  return removed;
}

}  // namespace sextant::cli
