#pragma once
// The simulated world of a distributed run (sextant-world): the only process that knows the
// world frame. It wires the parts below to a transport and runs the one step loop of
// sextant/model/step_loop.h with the agents' commands:
//
// lockstep: per round (one per step, or per RK4 stage) the sensing goes to every agent whose
//   answer can get through, and the round completes once every live agent answered
//   (LockstepRound; at most runtime.step_timeout_s, silent agents' sensing sent again). The
//   thread that receives a round's last command (the middleware's) completes it and opens the
//   next one; the main thread steps in only for deadlines, resends, agents lost or back, stop.
//   The same StepLoop as `sim` on the same doubles: bit-equal outputs.
// realtime: ticks on the wall clock at Scenario::realtime_rate_hz() (1 / dt unless
//   runtime.rate_hz says otherwise), one dt per tick, the newest commands
//   held (CommandHold: zero-order hold, ageing out after runtime.max_command_age_s).
//
// Parts: Roster (the agents' life cycle), LatestCommands (each agent's newest answer),
// LockstepRound, CommandHold, RunStatistics, RunRecorder (the outputs), a WorldTransport.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sextant/app/progress.h"
#include "sextant/model/record.h"
#include "sextant/model/step_loop.h"
#include "sextant/world/command_hold.h"
#include "sextant/world/latest_commands.h"
#include "sextant/world/lockstep_round.h"
#include "sextant/world/roster.h"
#include "sextant/world/run_statistics.h"
#include "sextant/world/transport.h"

namespace sextant::world {

struct WorldOptions {
  std::string out_dir;
  std::uint64_t run = 0;
  double start_timeout_s = 60.0;
  /// Wall-clock time (ns since the epoch) the launcher started; for the start-up time.
  std::int64_t launch_time_ns = 0;
  bool quiet = false;
  /// The progress lines: text on stdout, or JSON on stderr (`sextant-world --json`).
  app::ProgressFormat progress = app::ProgressFormat::kText;
  /// Write every applied body-frame command to OUT/commands.csv (step,stage,agent,v..,w..).
  bool record_commands = false;
  /// >= 0: tell the launcher of scripted kills and restarts on this descriptor
  /// (launcher/control_channel.h), so that it ends and starts the agents' processes.
  int control_fd = -1;
  /// How the run's participants discover each other (dds::discovery_name), for the summary.
  std::string discovery = "simple";
  /// The layout of the command, status and spec topics (dds::topic_layout_name), for the summary.
  std::string topics = "shared";
};

class WorldNode : private WorldEvents {
 public:
  using TransportFactory = std::function<std::unique_ptr<WorldTransport>(WorldEvents&)>;

  /// Builds the parts, then the transport (`make_transport`, which may hear from agents at
  /// once) and publishes every agent's spec.
  WorldNode(const Scenario& scenario, const WorldOptions& options,
            const TransportFactory& make_transport);
  ~WorldNode() override;
  WorldNode(const WorldNode&) = delete;
  WorldNode& operator=(const WorldNode&) = delete;

  /// Runs the scenario to its end (or until `stop`); returns the exit code (0 done, 1 failed:
  /// diverged, agents lost for good, start-up timed out, interrupted).
  int run(const std::atomic<bool>& stop);

 private:
  // WorldEvents, on the transport's threads.
  void on_command(CommandSample&& sample) override;
  void on_status(const StatusSample& sample, const WriterId& writer) override;
  void on_liveliness(const WriterId& writer, bool lost, bool back) override;
  void on_rejected(const std::string& what) override;

  bool wait_until_ready(const std::atomic<bool>& stop);
  int run_lockstep(const std::atomic<bool>& stop);
  int run_realtime(const std::atomic<bool>& stop);
  /// Realtime: says at the start (log and events.jsonl) when the clock does not keep the wall
  /// clock (runtime.rate_hz * dt != 1).
  void announce_clock();
  /// Applies the claimed lockstep round and, through the loop's observers, opens the next.
  /// Run by whichever thread claimed the round.
  void drive();
  /// The loop's observers: a round opens (its sensing goes out), a step was taken.
  void open_round(const Round& round);
  bool observe_step(long step, double t, const WorldState& state);
  void publish_sensing(const Round& round);
  void resend_silent();
  void record_commands(const Round& round, const std::vector<Twist>& commands);
  void publish_telemetry(bool force, bool finished);
  /// With mutex_ held: an event for events.jsonl, written by the loop's thread.
  void queue_event(nlohmann::json line) { pending_events_.push_back(std::move(line)); }
  void flush_events();
  void reject_locked(Rejection cause, const std::string& what);
  void fault_event(nlohmann::json line, double t);
  int finish(bool interrupted);

  const Scenario& scenario_;
  WorldOptions options_;
  RunRecorder recorder_;
  const app::StepProgress progress_;
  std::ofstream commands_csv_;
  std::optional<int> control_fd_;

  // Under mutex_: what the transport's threads update and the loop reads.
  std::mutex mutex_;
  std::condition_variable changed_;
  Roster roster_;
  LatestCommands latest_;
  LockstepRound round_;
  CommandHold hold_;
  RunStatistics stats_;
  std::vector<nlohmann::json> pending_events_;
  std::vector<char> expected_;  // per agent: its answer to the open round gets through
  bool lockstep_done_ = false;
  std::exception_ptr drive_error_;

  // Owned by whoever holds drive_mutex_ (lockstep) or the main thread (realtime): the loop,
  // the recorder and the transport's writers. Lock order: drive_mutex_, then mutex_.
  std::mutex drive_mutex_;
  StepLoop loop_;
  std::vector<Twist> commands_;  // the round being applied, reused
  std::vector<std::vector<NeighbourMeasurement>> sensed_;  // per agent, reused every round
  SenseWorkspace sense_workspace_;
  const std::atomic<bool>* stop_ = nullptr;
  Clock::time_point started_;
  Clock::time_point last_telemetry_;

  std::unique_ptr<WorldTransport> transport_;  // last: destroyed first (its callbacks end)
};

}  // namespace sextant::world
