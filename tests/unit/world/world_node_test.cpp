// The world process without a participant: WorldNode over a transport in memory whose agents
// are AgentControllers answering on a thread of their own (as the middleware's receive thread
// would). Lockstep equals `sim` byte for byte with noise, faults, RK4 and lost samples; silent
// agents miss deadlines; the start-up times out; realtime ticks; foreign samples are rejected;
// scripted kills reach the launcher's pipe.
#include "sextant/world/world_node.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <thread>

#include "sextant/formats/scenario_file.h"
#include "sextant/launcher/control_channel.h"
#include "sextant/model/simulator.h"
#include "support/files.h"

namespace sextant::world {
namespace {

using testing::read_json;
using testing::slurp;
using testing::test_dir;

constexpr std::uint64_t kRun = 77;

/// How the agents behind the fake transport behave.
struct FakeAgents {
  bool ready = true;         // say READY and match
  long drop_every = 0;       // ignore every k-th sensing sample received, per agent
  std::set<int> silent;      // agents that never answer
  bool foreign_commands = false;  // also send a command of no agent and one of another run
  bool impostor = false;  // another participant writes agent 0's commands, well-formed
  // Answer on the world's own thread as each sensing sample is written (realtime only: in
  // lockstep the last answer drives the next round, on the thread that wrote the sample), so
  // that what reaches the world does not depend on how the threads are scheduled.
  bool answer_at_once = false;
};

class FakeTransport : public WorldTransport {
 public:
  FakeTransport(const Scenario& scenario, WorldEvents& events, FakeAgents agents)
      : events_(events), agents_(std::move(agents)), prepared_(scenario.agents()),
        sent_(scenario.agents(), 0), received_(scenario.agents(), 0) {
    for (AgentSpec& spec : agent_specs(scenario)) controllers_.emplace_back(std::move(spec));
    worker_ = std::thread([this] { serve(); });
  }
  ~FakeTransport() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    worker_.join();
  }

  void publish_specs(const std::vector<AgentSpec>& specs, std::uint64_t run, Mode) override {
    std::lock_guard<std::mutex> lock(mutex_);
    run_ = run;
    if (!agents_.ready) return;
    for (const AgentSpec& spec : specs) queue_.push_back({Item::kStatus, spec.agent, {}});
    if (agents_.foreign_commands) queue_.push_back({Item::kForeign, 0, {}});
    wake_.notify_all();
  }
  void prepare_sensing(int agent, long step, int stage, double t,
                       const std::vector<NeighbourMeasurement>& measurements,
                       const Eigen::MatrixXd& compass) override {
    prepared_[agent] = SensingRound{step, stage, t, measurements, compass};
    round_begins_ = true;  // a round's samples are all prepared before the first is written
  }
  bool send_sensing(int agent) override {
    ++sent_[agent];
    if (round_begins_) first_.push_back(agent);  // not a resend: the round's first write
    round_begins_ = false;
    if (agents_.answer_at_once) {
      answer({Item::kSensing, agent, prepared_[agent]});
      return true;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back({Item::kSensing, agent, prepared_[agent]});
    wake_.notify_all();
    return true;
  }
  /// Sensing samples written to each agent (the world's thread only).
  const std::vector<long>& sent() const { return sent_; }
  /// The agent written first in each round, in the order of the rounds.
  const std::vector<int>& first_written() const { return first_; }
  void publish_telemetry(const WorldState&, long, long, double, double, double,
                         bool finished) override {
    finished_ = finished_ || finished;
  }
  bool sensing_matched(int) const override { return agents_.ready; }
  int command_writers() const override {
    return agents_.ready ? static_cast<int>(controllers_.size()) : 0;
  }
  int domain() const override { return 0; }

  bool finished_ = false;

 private:
  struct Item {
    enum Kind { kStatus, kSensing, kForeign } kind;
    int agent;
    SensingRound round;
  };

  static constexpr int kImpostor = 200;
  static constexpr std::uint8_t kStatusEntity = 1, kCommandEntity = 2;
  /// A writer of agent i's participant (the GUID prefix is the participant, the last byte the
  /// entity).
  static WriterId writer_of(int participant, std::uint8_t entity) {
    WriterId id{};
    id[0] = static_cast<std::uint8_t>(participant);
    id[15] = entity;
    return id;
  }

  void serve() {
    for (;;) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
        if (stop_) return;
        item = std::move(queue_.front());
        queue_.pop_front();
      }
      if (item.kind == Item::kStatus) {
        StatusSample status;
        status.agent = item.agent;
        status.run = run_;
        status.state = AgentState::kReady;
        status.scheduling = "normal";
        events_.on_status(status, writer_of(item.agent, kStatusEntity));
        continue;
      }
      if (item.kind == Item::kForeign) {
        CommandSample nobody;
        nobody.agent = 99;
        nobody.run = run_;
        nobody.writer = writer_of(0, kCommandEntity);
        events_.on_command(std::move(nobody));
        CommandSample other_run;
        other_run.agent = 0;
        other_run.run = run_ + 1;
        other_run.writer = writer_of(0, kCommandEntity);
        events_.on_command(std::move(other_run));
        continue;
      }
      answer(item);
    }
  }

  /// Agent item.agent's answer to the sensing sample `item`.
  void answer(const Item& item) {
    const int i = item.agent;
    ++received_[i];
    if (agents_.drop_every > 0 && received_[i] % agents_.drop_every == 0) return;
    if (agents_.silent.count(i) != 0) return;
    CommandSample command;
    command.agent = i;
    command.run = run_;
    command.step = item.round.step;
    command.stage = item.round.stage;
    command.twist = controllers_[i].command(item.round.measurements, item.round.R_W_B);
    command.writer = writer_of(i, kCommandEntity);
    if (agents_.impostor && i == 0) {
      // Before the real answer, the same command with v = (5, 0, 0) from a participant that
      // read the run's nonce and the step off the domain.
      CommandSample fake = command;
      fake.twist.v = Eigen::Vector3d(5.0, 0.0, 0.0);
      fake.writer = writer_of(kImpostor, kCommandEntity);
      events_.on_command(std::move(fake));
    }
    events_.on_command(std::move(command));
  }

  WorldEvents& events_;
  FakeAgents agents_;
  std::vector<AgentController> controllers_;
  std::vector<SensingRound> prepared_;  // the world's thread only
  std::vector<long> sent_;              // the world's thread only
  std::vector<int> first_;              // the world's thread only
  bool round_begins_ = false;           // the world's thread only
  std::vector<long> received_;          // whoever answers: the worker, or the world's thread
  std::uint64_t run_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Item> queue_;
  bool stop_ = false;
  std::thread worker_;
};

Scenario fig12(double duration, const std::string& extra = "") {
  const std::string path = std::string(SEXTANT_SOURCE_DIR) + "/deploy/scenarios/fig12_frameless_3d.yaml";
  std::string text = slurp(path);
  text.replace(text.find("duration: 30.0"), 14, "duration: " + std::to_string(duration));
  return parse_scenario_text(text + extra, path);
}

struct WorldRun {
  int exit_code = -1;
  nlohmann::json summary;
  std::vector<nlohmann::json> events;
  bool telemetry_finished = false;
  std::vector<long> sensing_sent;  // per agent, as the transport saw the world write them
  std::vector<int> first_written;  // per round, the agent whose sample the world wrote first
};

WorldRun run_world(const Scenario& scenario, const testing::fs::path& out, FakeAgents agents,
                   WorldOptions options = {}) {
  options.out_dir = out.string();
  options.run = kRun;
  options.quiet = true;
  FakeTransport* transport = nullptr;
  std::atomic<bool> stop{false};
  WorldRun result;
  {
    WorldNode node(scenario, options, [&](WorldEvents& events) {
      auto t = std::make_unique<FakeTransport>(scenario, events, agents);
      transport = t.get();
      return t;
    });
    result.exit_code = node.run(stop);
    result.telemetry_finished = transport->finished_;
    result.sensing_sent = transport->sent();
    result.first_written = transport->first_written();
  }
  result.summary = read_json(out / "summary.json");
  std::istringstream lines(slurp(out / "events.jsonl"));
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) result.events.push_back(nlohmann::json::parse(line));
  }
  return result;
}

/// `sextant sim` of the scenario into `out` (the outputs the distributed run must equal).
void run_sim(const Scenario& scenario, const testing::fs::path& out) {
  RunRecorder recorder(scenario, out.string(), "sim");
  const long steps = scenario.steps();
  const SimulationResult result = simulate(
      scenario,
      [&](long step, double t, const WorldState& state) {
        recorder.observe(step, t, state, step == steps);
        return true;
      },
      [&](nlohmann::json line, double t) { recorder.event(std::move(line), t); });
  recorder.finish(result.final_state, result.steps);
}

void expect_equal_outputs(const testing::fs::path& a, const testing::fs::path& b) {
  for (const char* file : {"trajectory.csv", "errors.csv"}) {
    const std::string left = slurp(a / file), right = slurp(b / file);
    EXPECT_GT(left.size(), 1000u) << file;
    EXPECT_TRUE(left == right) << file << " of the world differs from sim's";
  }
}

int count(const std::vector<nlohmann::json>& events, const std::string& name) {
  int n = 0;
  for (const nlohmann::json& e : events) n += e.value("event", "") == name;
  return n;
}

TEST(WorldNode, LockstepEqualsSimByteForByteWithNoise) {
  const auto dir = test_dir();
  const Scenario s = fig12(2.0, "noise: {bearing_std_deg: 0.5, orientation_std_deg: 0.5, seed: 4}\n");
  const WorldRun run = run_world(s, dir / "world", {});
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  expect_equal_outputs(dir / "world", dir / "sim");
  EXPECT_EQ(run.summary["steps"], s.steps());
  EXPECT_EQ(run.summary["agents_lost"], nlohmann::json::array());
  EXPECT_EQ(run.summary["rejected_samples"], 0);
  EXPECT_EQ(run.summary["deadlines_missed"], 0);
  EXPECT_EQ(count(run.events, "all_matched"), 1);
  EXPECT_TRUE(run.telemetry_finished);
}

/// Every agent is written first in about as many rounds as any other (the writes of a round
/// start at a rotating agent, docs/runtime.md "The realtime clock"): written in agent order,
/// agent 0 would always be first and the highest agent always last.
void expect_rotating_writes(const WorldRun& run, int agents) {
  std::vector<int> firsts(static_cast<size_t>(agents), 0);
  for (int i : run.first_written) ++firsts[static_cast<size_t>(i)];
  const auto [least, most] = std::minmax_element(firsts.begin(), firsts.end());
  EXPECT_GE(run.first_written.size(), static_cast<size_t>(4 * agents));
  EXPECT_GT(*least, 0) << "an agent is never written first";
  EXPECT_LE(*most - *least, 1) << "some agents are written first more often than others";
}

TEST(WorldNode, TheSensingWritesOfARoundStartAtARotatingAgent) {
  const auto dir = test_dir();
  // Lockstep: the order changes nothing that is simulated (equal to sim byte for byte).
  const Scenario s = fig12(0.6);
  const WorldRun run = run_world(s, dir / "world", {});
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  expect_equal_outputs(dir / "world", dir / "sim");
  ASSERT_EQ(run.summary["agents"].get<int>(), 8);
  expect_rotating_writes(run, 8);
  // Realtime, where the agents written last in a busy tick are the ones late.
  Scenario r = fig12(0.5);
  r.runtime.mode = Mode::kRealtime;
  r.runtime.rate_hz = 1.0 / r.dt;
  FakeAgents agents;
  agents.answer_at_once = true;
  const WorldRun realtime = run_world(r, dir / "realtime", agents);
  EXPECT_EQ(realtime.exit_code, 0);
  expect_rotating_writes(realtime, 8);
}

TEST(WorldNode, LockstepWithEveryFaultKindEqualsSim) {
  const auto dir = test_dir();
  const Scenario s = fig12(3.0, R"(faults:
  - {at: 0.5, kill: 3, restart_after: 0.5}
  - {at: 0.2, until: 1.5, drop: 0.3, topic: sensing}
  - {at: 0.0, until: 2.0, delay_ms: 50, jitter_ms: 10, topic: command}
  - {at: 2.0, until: 2.5, freeze: 2}
  - {at: 2.6, until: 2.7, drop: 1.0, topic: command}
)");
  const WorldRun run = run_world(s, dir / "world", {});
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  expect_equal_outputs(dir / "world", dir / "sim");
  EXPECT_EQ(count(run.events, "agent_killed"), 1);
  EXPECT_EQ(count(run.events, "agent_restarted"), 1);
  EXPECT_EQ(run.summary["deadlines_missed"], 0);  // nobody is waited for in vain
  EXPECT_EQ(run.summary["faults"].size(), 5u);
}

TEST(WorldNode, LockstepRk4EqualsSimRoundByRoundStage) {
  const auto dir = test_dir();
  Scenario s = fig12(1.0);
  s.integrator = Integrator::kRk4;
  WorldOptions options;
  options.record_commands = true;
  const WorldRun run = run_world(s, dir / "world", {}, options);
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  expect_equal_outputs(dir / "world", dir / "sim");
  // commands.csv: a row per agent per stage of every step.
  std::istringstream csv(slurp(dir / "world/commands.csv"));
  long rows = -1;  // the header
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, s.steps() * Rk4Stages::kStages * s.agents());
}

TEST(WorldNode, LostSensingIsSentAgainAndTheRunStillEqualsSim) {
  const auto dir = test_dir();
  const Scenario s = fig12(1.0);
  FakeAgents lossy;
  lossy.drop_every = 7;
  const WorldRun run = run_world(s, dir / "world", lossy);
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  expect_equal_outputs(dir / "world", dir / "sim");
  EXPECT_GE(run.summary["sensing_resent"].get<long>(), s.agents() * (s.steps() / 7));
  EXPECT_EQ(run.summary["deadlines_missed"], 0);
}

TEST(WorldNode, ASilentAgentMissesTheDeadlineAndTheOthersGoOn) {
  const auto dir = test_dir();
  Scenario s = fig12(0.2);
  // The deadline is what is tested, so it is a time; the others answer on the transport's
  // thread within microseconds, which a 50 ms deadline raced under a loaded sanitizer build:
  // 2 s is waited once (agent 5 is not waited for again), and no thread is starved that long.
  s.runtime.step_timeout_s = 2.0;
  FakeAgents agents;
  agents.silent = {5};
  const WorldRun run = run_world(s, dir / "world", agents);
  EXPECT_EQ(run.exit_code, 0);  // still live: not lost, not a failure
  EXPECT_EQ(run.summary["steps"], s.steps());
  EXPECT_EQ(run.summary["deadlines_missed"], 1);  // then not waited for again
  EXPECT_EQ(count(run.events, "deadline_missed"), 1);
  EXPECT_EQ(run.summary["missing_commands"], s.steps() - 1);
}

TEST(WorldNode, AgentsThatNeverMatchTimeOutTheStart) {
  const auto dir = test_dir();
  const Scenario s = fig12(1.0);
  FakeAgents absent;
  absent.ready = false;
  WorldOptions options;
  options.start_timeout_s = 0.2;
  const WorldRun run = run_world(s, dir / "world", absent, options);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(run.summary["steps"], 0);
  ASSERT_EQ(count(run.events, "start_timeout"), 1);
}

TEST(WorldNode, RealtimeTicksEveryStepAndHoldsTheCommands) {
  const auto dir = test_dir();
  Scenario s = fig12(0.5);
  s.runtime.mode = Mode::kRealtime;
  s.runtime.rate_hz = 1.0 / s.dt;  // 100 Hz: 50 ticks
  FakeAgents agents;
  agents.answer_at_once = true;  // every sample answered before the next tick, however loaded
  const WorldRun run = run_world(s, dir / "world", agents);
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.summary["steps"], s.steps());
  EXPECT_EQ(run.summary["mode"], "realtime");
  EXPECT_EQ(run.summary["rate_hz"], 100.0);
  // The world wrote every agent's sensing on every tick, and counted every answer.
  EXPECT_EQ(run.summary["agents"].get<int>(), 8);
  ASSERT_EQ(run.sensing_sent.size(), 8u);
  const nlohmann::json totals = run.events[run.events.size() - 1];
  ASSERT_EQ(totals["event"], "command_totals");
  ASSERT_EQ(totals["agents"].size(), 8u);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(run.sensing_sent[i], s.steps()) << "agent " << i;
    EXPECT_EQ(totals["agents"][i]["commands"].get<long>(), run.sensing_sent[i]) << "agent " << i;
  }
  // The formation moved towards its target (errors.csv: t,bearing_error,sync_error).
  std::istringstream errors(slurp(dir / "world/errors.csv"));
  std::string header, first;
  std::getline(errors, header);
  std::getline(errors, first);
  EXPECT_LT(run.summary["final_bearing_error"].get<double>(),
            std::stod(testing::split(first)[1]));
}

TEST(WorldNode, CommandsOfNoAgentOrAnotherRunAreRejectedAndCounted) {
  const auto dir = test_dir();
  const Scenario s = fig12(0.2);
  FakeAgents agents;
  agents.foreign_commands = true;
  const WorldRun run = run_world(s, dir / "world", agents);
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.summary["rejected_samples"], 2);
  EXPECT_EQ(run.summary["rejections"],
            (nlohmann::json{{"unknown_agent", 1}, {"foreign_run", 1}}));
  expect_equal_outputs(dir / "world", dir / "sim");
}

TEST(WorldNode, CommandsForAnAgentFromAnotherParticipantAreNotApplied) {
  const auto dir = test_dir();
  const Scenario s = fig12(0.5);
  FakeAgents agents;
  agents.impostor = true;
  const WorldRun run = run_world(s, dir / "world", agents);
  run_sim(s, dir / "sim");
  EXPECT_EQ(run.exit_code, 0);
  // One impostor sample per round agent 0 answered: every step, and again for each round the
  // world resent after its deadline (a busy machine); every one of them rejected.
  ASSERT_EQ(run.summary["rejections"].size(), 1u);
  const long rejected = run.summary["rejections"]["foreign_sender"].get<long>();
  EXPECT_GE(rejected, s.steps());
  EXPECT_LE(rejected, s.steps() + run.summary["sensing_resent"].get<long>());
  EXPECT_EQ(run.summary["rejected_samples"].get<long>(), rejected);
  expect_equal_outputs(dir / "world", dir / "sim");  // none of them moved agent 0
}

TEST(WorldNode, ScriptedKillsAndRestartsAreToldToTheLauncher) {
  const auto dir = test_dir();
  Scenario s = fig12(0.6, "faults:\n  - {at: 0.2, kill: 3, restart_after: 0.2}\n");
  s.runtime.mode = Mode::kRealtime;
  s.runtime.rate_hz = 1.0 / s.dt;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  WorldOptions options;
  options.control_fd = fds[1];
  const WorldRun run = run_world(s, dir / "world", {}, options);
  ::close(fds[1]);
  EXPECT_EQ(run.exit_code, 0);
  launcher::ControlReader reader(fds[0]);
  const std::vector<launcher::ProcessAction> actions = reader.read_available();
  using Kind = launcher::ProcessAction::Kind;
  EXPECT_EQ(actions, (std::vector<launcher::ProcessAction>{{Kind::kKill, 3}, {Kind::kRestart, 3}}));
  EXPECT_TRUE(reader.closed());
  EXPECT_EQ(reader.malformed(), 0);
}

}  // namespace
}  // namespace sextant::world
