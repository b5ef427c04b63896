#include "sextant/launcher/run_supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "sextant/launcher/control_channel.h"
#include "sextant/launcher/shm_janitor.h"

namespace sextant::launcher {

namespace {

using std::chrono::milliseconds;

/// How often the launcher looks at its children when nothing else wakes it.
constexpr milliseconds kSuperviseTick{20};
/// Pause between two agents' starts: a discovery storm of many participants at once has hit
/// an internal assert of Fast DDS 2.9 (DESIGN.md); longer above kStaggerAbove agents.
constexpr milliseconds kStagger{5};
constexpr milliseconds kStaggerLarge{20};
constexpr int kStaggerAbove = 16;
/// The agents leave by themselves once the world is gone; after this they are ended.
constexpr milliseconds kAgentsLeaveGrace{1500};
/// SIGTERM to SIGKILL for processes that outlived kAgentsLeaveGrace.
constexpr milliseconds kTerminateGrace{2000};
/// An interrupted world that has not closed its outputs after this is killed.
constexpr std::chrono::seconds kWorldStopGrace{10};
/// A world still running this long after every agent's process exited by itself (an agent
/// program that never served, or every agent crashed) is stopped: nothing can answer it. At
/// the normal end the agents leave only after the world wrote its outputs and it exits
/// at once.
constexpr std::chrono::seconds kWorldAloneGrace{3};

std::atomic<int> g_interrupts{0};
void on_interrupt(int) { ++g_interrupts; }

/// Installs on_interrupt for SIGINT / SIGTERM for its lifetime.
class InterruptScope {
 public:
  InterruptScope() {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
    g_interrupts = 0;
  }
  ~InterruptScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

/// The pipe of control_channel.h: the world writes, the launcher reads.
struct ControlPipe {
  ControlPipe() {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
    }
    reader = std::make_unique<ControlReader>(fds[0]);
    write_fd = fds[1];
  }
  ~ControlPipe() { close_write_end(); }
  void close_write_end() {
    if (write_fd >= 0) ::close(write_fd);
    write_fd = -1;
  }
  std::unique_ptr<ControlReader> reader;
  int write_fd = -1;
};

std::string exit_description(const ProcessGroup::Exit& e) {
  return e.signaled ? "signal " + std::to_string(e.code - 128) : "code " + std::to_string(e.code);
}

/// "code 0: agents 0, 1, 2; signal 11: agent 3" for the agents' own exits.
std::string describe_exits(const std::vector<std::optional<ProcessGroup::Exit>>& exits) {
  std::map<std::string, std::vector<int>> agents_by_exit;
  for (size_t i = 0; i < exits.size(); ++i) {
    agents_by_exit[exit_description(*exits[i])].push_back(static_cast<int>(i));
  }
  std::string text;
  for (const auto& [exit, agents] : agents_by_exit) {
    text += (text.empty() ? "" : "; ") + exit + (agents.size() == 1 ? ": agent " : ": agents ");
    for (size_t k = 0; k < agents.size(); ++k) {
      text += (k == 0 ? "" : ", ") + std::to_string(agents[k]);
    }
  }
  return text;
}

/// LOGS/exits.jsonl: how every process of the run ended, one JSON object a line (docs/runtime.md,
/// "Processes"): {"process", "pid", "exit_code"} or {"process", "pid", "signal", "by"} with by
/// "script" (run --kill-processes), "launcher" (ended by the launcher: an interrupt, or a
/// process that outlived the run) or "itself" (a crash: nobody here sent that signal).
void write_exits(const std::string& path, const std::vector<ProcessGroup::Exit>& exits,
                 const std::set<pid_t>& scripted) {
  std::ofstream out(path);
  for (const ProcessGroup::Exit& e : exits) {
    out << "{\"process\": \"" << e.label << "\", \"pid\": " << e.pid;
    if (!e.signaled) {
      out << ", \"exit_code\": " << e.code << "}\n";
      continue;
    }
    const char* by = scripted.count(e.pid) ? "script" : e.signaled_by_us ? "launcher" : "itself";
    out << ", \"signal\": " << e.code - 128 << ", \"by\": \"" << by << "\"}\n";
    if (std::string(by) == "itself") {
      spdlog::error("{} (pid {}) ended by signal {} that nobody sent it (a crash)", e.label, e.pid,
                    e.code - 128);
    }
  }
}

/// Waits up to kSuperviseTick for the world to say something (or a signal).
void wait_for_world(const ControlPipe* pipe) {
  if (pipe == nullptr || pipe->reader->closed()) {
    std::this_thread::sleep_for(kSuperviseTick);
    return;
  }
  pollfd fd{pipe->reader->fd(), POLLIN, 0};
  ::poll(&fd, 1, static_cast<int>(kSuperviseTick.count()));
}

}  // namespace

int supervise(const RunPlan& plan) {
  ShmJanitor janitor(plan.domain, "/dev/shm", plan.shm);
  InterruptScope interrupts;
  std::unique_ptr<ControlPipe> control;
  if (plan.kill_processes) control = std::make_unique<ControlPipe>();

  int code = 1;
  std::vector<pid_t> spawned;
  {
    ProcessGroup children;
    std::vector<std::string> world_args = plan.world;
    if (control) world_args.insert(world_args.end(), {"--control-fd", std::to_string(control->write_fd)});
    const pid_t world = children.spawn("world", world_args, "", plan.scheduling,
                                       control ? control->write_fd : -1);
    if (control) control->close_write_end();  // ours; the world's copy signals its end
    std::vector<pid_t> agents;
    std::vector<int> incarnation(plan.agents.size(), 0);  // processes started per agent
    std::map<pid_t, int> agent_of;                        // every agent process started
    std::map<pid_t, std::string> log_of;
    // Per agent: how its current process ended by itself (not by the script); empty while it
    // runs or was killed as scripted.
    std::vector<std::optional<ProcessGroup::Exit>> exited(plan.agents.size());
    auto spawn_agent = [&](int i) {
      const std::string suffix =
          incarnation[i] == 0 ? "" : "-" + std::to_string(incarnation[i] + 1);
      ++incarnation[i];
      const std::string log = plan.logs + "/agent-" + std::to_string(i) + suffix + ".log";
      const pid_t pid =
          children.spawn("agent " + std::to_string(i), plan.agents[i], log, plan.scheduling);
      agent_of[pid] = i;
      log_of[pid] = log;
      exited[i].reset();
      return pid;
    };
    const milliseconds stagger =
        static_cast<int>(plan.agents.size()) > kStaggerAbove ? kStaggerLarge : kStagger;
    for (size_t i = 0; i < plan.agents.size() && g_interrupts == 0; ++i) {
      agents.push_back(spawn_agent(static_cast<int>(i)));
      std::this_thread::sleep_for(stagger);
    }
    if (!plan.quiet) {
      std::cout << "run: world (pid " << world << ") and " << agents.size()
                << " agent processes on DDS domain " << plan.domain << ", scheduling "
                << scheduling_name(plan.scheduling) << "; agent logs in " << plan.logs
                << std::endl;
    }

    bool world_done = false;
    bool forwarded = false;
    auto forwarded_at = std::chrono::steady_clock::now();
    std::optional<std::chrono::steady_clock::time_point> all_exited_at;
    std::set<pid_t> killed;  // ended by the script: their exit is no failure
    while (!world_done) {
      if (control && !forwarded) {
        for (const ProcessAction& a : control->reader->read_available()) {
          if (a.agent < 0 || a.agent >= static_cast<int>(agents.size())) continue;
          if (a.kind == ProcessAction::Kind::kKill && children.running(agents[a.agent])) {
            // No goodbye: the world finds out by the agent's liveliness lease.
            children.signal(agents[a.agent], SIGKILL);
            killed.insert(agents[a.agent]);
            if (!plan.quiet) {
              std::cout << "run: agent " << a.agent << " (pid " << agents[a.agent]
                        << ") killed as scripted" << std::endl;
            }
          } else if (a.kind == ProcessAction::Kind::kRestart) {
            agents[a.agent] = spawn_agent(a.agent);
            if (!plan.quiet) {
              std::cout << "run: agent " << a.agent << " restarted as scripted (pid "
                        << agents[a.agent] << ")" << std::endl;
            }
          }
        }
      }
      for (const ProcessGroup::Exit& e : children.reap()) {
        if (e.pid == world) {
          world_done = true;
          code = e.signaled ? 1 : e.code;
          if (e.signaled) spdlog::error("the world process died (signal {})", e.code - 128);
        } else if (agent_of.count(e.pid) != 0 && killed.count(e.pid) == 0) {
          const int i = agent_of[e.pid];
          if (agents[i] == e.pid) exited[i] = e;
          if (!forwarded && (e.signaled || e.code != 0)) {
            spdlog::warn("{} (pid {}) exited with {}; its log: {}", e.label, e.pid,
                         exit_description(e), log_of[e.pid]);
          }
        }
      }
      const bool all_exited =
          !agents.empty() && agents.size() == plan.agents.size() &&
          std::all_of(exited.begin(), exited.end(), [](const auto& e) { return e.has_value(); });
      if (!all_exited) {
        all_exited_at.reset();
      } else if (!all_exited_at) {
        all_exited_at = std::chrono::steady_clock::now();
      } else if (!world_done && !forwarded &&
                 std::chrono::steady_clock::now() - *all_exited_at > kWorldAloneGrace) {
        // Nothing is left to answer the world: stop it (it closes its outputs) and say why.
        std::cerr << "run: every agent process exited by itself while the world was still "
                  << "running (agent program " << plan.agents.front().front() << "; "
                  << describe_exits(exited) << "); their logs are in " << plan.logs
                  << "; stopping the world" << std::endl;
        children.signal(world, SIGINT);
        forwarded = true;
        forwarded_at = std::chrono::steady_clock::now();
      }
      if (g_interrupts > 0 && !forwarded) {
        // Ctrl-C: the world closes its outputs first, then the agents go.
        std::cerr << "run: interrupted; stopping the world and the agents" << std::endl;
        children.signal(world, SIGINT);
        forwarded = true;
        forwarded_at = std::chrono::steady_clock::now();
      }
      if (forwarded && !world_done &&
          (g_interrupts > 1 ||
           std::chrono::steady_clock::now() - forwarded_at > kWorldStopGrace)) {
        children.signal(world, SIGKILL);
      }
      if (!world_done) wait_for_world(forwarded ? nullptr : control.get());
    }
    if (!children.wait_all(kAgentsLeaveGrace)) children.terminate_all(kTerminateGrace);
    if (g_interrupts > 0) code = code == 0 ? 1 : code;
    spawned = children.spawned_pids();
    write_exits(plan.logs + "/exits.jsonl", children.exits(), killed);
  }
  const std::vector<std::string> removed = janitor.clean(spawned);
  if (!removed.empty()) {
    spdlog::debug("removed {} shared-memory files left by the run", removed.size());
  }
  return code;
}

}  // namespace sextant::launcher
