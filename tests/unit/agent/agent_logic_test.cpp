// The agent's logic without a participant: AgentLogic driven through a transport in memory,
// the samples built and decoded by the same conversion the DDS transport uses (convert.h).
#include "agent_logic.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sextant/base/error.h"
#include "sextant/dds/convert.h"

namespace sextant::agent {
namespace {

/// A bound on how long a test waits for the logic's main loop (100 ms polls): a hang fails the
/// test instead of blocking ctest; no assertion is made on how long anything took.
constexpr std::chrono::seconds kPatience{20};

const ParticipantId kWorld{1, 2, 3};
const ParticipantId kStranger{9, 9, 9};

struct WrittenCommand {
  std::uint64_t run;
  long step;
  int stage;
  Twist twist;
};

class MemoryTransport : public AgentTransport {
 public:
  void publish_status(const StatusReport& status) override {
    std::lock_guard<std::mutex> lock(mutex_);
    statuses_.push_back(status);
    changed_.notify_all();
  }
  void assert_liveliness() override {
    std::lock_guard<std::mutex> lock(mutex_);
    ++asserted_;
    changed_.notify_all();
  }
  void open_control(Mode mode) override {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    mode_ = mode;
    ++opened_;
    changed_.notify_all();
  }
  void close_control() override {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = false;
    changed_.notify_all();
  }
  bool control_matched() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return open_ && matched_;
  }
  bool write_command(std::uint64_t run, long step, int stage, const Twist& twist,
                     double) override {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_TRUE(open_) << "a command written with no command writer";
    commands_.push_back({run, step, stage, twist});
    changed_.notify_all();
    return true;
  }

  void set_matched(bool matched) {
    std::lock_guard<std::mutex> lock(mutex_);
    matched_ = matched;
  }
  /// Waits until `condition(*this)` holds (under the lock); false after kPatience.
  template <class Condition>
  bool wait(Condition condition) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, kPatience, [&] { return condition(*this); });
  }
  bool has_status(AgentState state) const {
    for (const StatusReport& s : statuses_) {
      if (s.state == state) return true;
    }
    return false;
  }

  // Read under wait() or once the logic stopped.
  std::vector<StatusReport> statuses_;
  std::vector<WrittenCommand> commands_;
  bool open_ = false;
  int opened_ = 0;
  int asserted_ = 0;
  Mode mode_ = Mode::kLockstep;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool matched_ = false;
};

/// A sensing sample as the DDS transport hands it over: the logic decodes it.
class Sample : public ReceivedSensing {
 public:
  explicit Sample(msg::Sensing sample) : sample_(std::move(sample)) {}
  void decode(const AgentSpec& spec, std::uint64_t run, SensingRound& round) const override {
    dds::from_message(sample_, spec, run, round);
  }
  msg::Sensing sample_;
};

AgentSpec two_neighbour_spec(Law law = Law::kFrameless) {
  AgentSpec spec;
  spec.agent = 0;
  spec.dimension = 3;
  spec.law = law;
  spec.gains.position = 1.5;
  spec.gains.orientation = 0.5;
  spec.targets = {{1, Eigen::Vector3d(1, 0, 0)}, {2, Eigen::Vector3d(0, 1, 0)}};
  return spec;
}

SpecReceived spec_of_run(std::uint64_t run, Mode mode = Mode::kLockstep,
                         bool finished = false) {
  return SpecReceived{two_neighbour_spec(), 3, run, mode, finished};
}

std::vector<NeighbourMeasurement> measurements() {
  NeighbourMeasurement a;
  a.neighbour = 1;
  a.g_B = Eigen::Vector3d(0.6, 0.8, 0.0);
  a.R_B_Bj = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  NeighbourMeasurement b = a;
  b.neighbour = 2;
  b.g_B = Eigen::Vector3d(0.0, 0.6, -0.8);
  b.R_B_Bj = Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return {a, b};
}

Sample sensing(std::uint64_t run, long step, int agent = 0) {
  return Sample(dds::to_message(agent, run, step, 0, 0.01 * step, 3, measurements(),
                                Eigen::MatrixXd()));
}

/// The logic serving on its own thread, stopped and joined at the end.
class Serving {
 public:
  Serving(AgentLogicOptions options, MemoryTransport& transport)
      : logic(options, transport), thread_([this] {
          try {
            code = logic.run(stop);
          } catch (const InputError& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            error = e.what();
            code = 2;
          }
        }) {}
  ~Serving() { join(); }
  int join() {
    stop = true;
    if (thread_.joinable()) thread_.join();
    return code;
  }
  /// Waits for run() to return by itself; -1 if it did not within kPatience.
  int wait_exit() {
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    while (code == -1 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return code;
  }

  AgentLogic logic;
  std::atomic<bool> stop{false};
  std::atomic<int> code{-1};
  std::string error;

 private:
  std::mutex mutex_;
  std::thread thread_;
};

AgentLogicOptions options_for_run(std::uint64_t run) {
  AgentLogicOptions options;
  options.agent = 0;
  options.run = run;
  return options;
}

/// Serving starts the logic (which opens its control endpoints), the world's spec starts the
/// run, the matching makes it ready.
void make_ready(Serving& serving, MemoryTransport& transport, std::uint64_t run) {
  serving.logic.on_spec(spec_of_run(run), kWorld);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.open_; }));
  transport.set_matched(true);
  ASSERT_TRUE(transport.wait(
      [](const MemoryTransport& t) { return t.has_status(AgentState::kReady); }));
}

TEST(AgentLogic, AnswersTheWorldsRoundsWithThePaperLaw) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  ASSERT_FALSE(transport.statuses_.empty());
  EXPECT_EQ(transport.statuses_[0].state, AgentState::kStarting);
  EXPECT_EQ(transport.statuses_[0].message, "waiting for the formation spec");
  make_ready(serving, transport, 5);
  EXPECT_EQ(transport.mode_, Mode::kLockstep);

  serving.logic.on_sensing(sensing(5, 3), kWorld);
  ASSERT_EQ(transport.commands_.size(), 1u);  // written on the caller's thread
  const WrittenCommand& c = transport.commands_[0];
  EXPECT_EQ(c.run, 5u);
  EXPECT_EQ(c.step, 3);
  EXPECT_EQ(c.stage, 0);
  const Twist expected = AgentController(two_neighbour_spec()).command(measurements(),
                                                                       Eigen::MatrixXd());
  EXPECT_EQ(c.twist.v, expected.v);  // the same doubles as `sim`'s law
  EXPECT_EQ(c.twist.w, expected.w);
  EXPECT_GT(expected.v.norm(), 0.0);
  const AgentCounters counters = serving.logic.counters();
  EXPECT_EQ(counters.commands, 1u);
  EXPECT_EQ(counters.last_step, 3);
  EXPECT_EQ(counters.rejected, 0u);
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, RejectsBadSamplesCountsThemAndReportsThem) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  make_ready(serving, transport, 5);

  Sample nan_sample = sensing(5, 1);
  nan_sample.sample_.neighbours()[0].g_B()[1] = std::numeric_limits<double>::quiet_NaN();
  Sample short_sample = sensing(5, 2);
  short_sample.sample_.neighbours()[1].R_B_Bj().resize(4);
  serving.logic.on_sensing(nan_sample, kWorld);
  serving.logic.on_sensing(short_sample, kWorld);
  serving.logic.on_sensing(sensing(5, 3, /*agent=*/2), kWorld);  // another agent's
  serving.logic.on_sensing(sensing(4, 4), kWorld);               // another run's
  serving.logic.on_sensing(sensing(5, 5), kStranger);            // not from the world
  serving.logic.on_rejected("a spec the transport could not read");
  EXPECT_TRUE(transport.commands_.empty());
  EXPECT_EQ(serving.logic.counters().rejected, 6u);
  // The next status carries them (at the next poll, not a second later).
  EXPECT_TRUE(transport.wait([](const MemoryTransport& t) {
    return t.statuses_.back().state == AgentState::kReady && t.statuses_.back().rejected == 6;
  }));
  serving.logic.on_sensing(sensing(5, 6), kWorld);
  EXPECT_EQ(transport.commands_.size(), 1u);  // still serving
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, SpecsOfOtherRunsOrParticipantsAreRejected) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  serving.logic.on_spec(spec_of_run(6), kWorld);  // this agent serves run 5
  EXPECT_EQ(serving.logic.counters().rejected, 1u);
  SpecReceived other_agent = spec_of_run(5);
  other_agent.spec.agent = 1;
  serving.logic.on_spec(other_agent, kWorld);
  EXPECT_EQ(serving.logic.counters().rejected, 2u);
  make_ready(serving, transport, 5);
  // The run's spec again from someone else: not the run's world.
  serving.logic.on_spec(spec_of_run(5), kStranger);
  EXPECT_EQ(serving.logic.counters().rejected, 3u);
  // Its sensing still counts only from the world.
  serving.logic.on_sensing(sensing(5, 1), kStranger);
  EXPECT_EQ(serving.logic.counters().rejected, 4u);
  EXPECT_TRUE(transport.commands_.empty());
  EXPECT_EQ(transport.opened_, 1);  // no second run was started
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, FollowsANewRunWhenNoneWasAsked) {
  MemoryTransport transport;
  Serving serving(options_for_run(0), transport);
  make_ready(serving, transport, 7);
  serving.logic.on_spec(spec_of_run(8, Mode::kRealtime), kStranger);  // a new world's run
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.opened_ == 2; }));
  EXPECT_EQ(transport.mode_, Mode::kRealtime);
  serving.logic.on_sensing(sensing(8, 1), kStranger);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return !t.commands_.empty(); }));
  EXPECT_EQ(transport.commands_[0].run, 8u);
  serving.logic.on_sensing(sensing(7, 2), kWorld);  // the old world and run: no longer served
  EXPECT_EQ(transport.commands_.size(), 1u);
  EXPECT_EQ(serving.logic.counters().rejected, 1u);
  EXPECT_EQ(serving.join(), 0);
}

// The control endpoints are opened at the start, before any spec, and kept for the spec's run
// (the QoS is the same in both modes): under DDS-Security their discovery and crypto tokens then
// travel in the agent's first round with the status writer and the spec reader, instead of a
// second round after the spec that a lost datagram could hold up for the 3 s period of Fast
// DDS's volatile-message heartbeat (docs/security.md, "Start-up of a secure run").
TEST(AgentLogic, OpensItsControlEndpointsBeforeTheSpecAndKeepsThemForItsRun) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.open_; }));
  // Matched before the spec: still not ready, nothing is served yet.
  transport.set_matched(true);
  serving.logic.on_sensing(sensing(5, 1), kWorld);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.asserted_ >= 2; }));
  EXPECT_FALSE(transport.has_status(AgentState::kReady));
  EXPECT_TRUE(transport.commands_.empty());
  serving.logic.on_spec(spec_of_run(5, Mode::kRealtime), kWorld);
  ASSERT_TRUE(
      transport.wait([](const MemoryTransport& t) { return t.has_status(AgentState::kReady); }));
  EXPECT_EQ(transport.opened_, 1);  // the endpoints of the start serve the run: not reopened
  EXPECT_TRUE(transport.open_);
  // The run's STARTING ("spec received") comes before its READY.
  const auto spec_status = std::find_if(
      transport.statuses_.begin(), transport.statuses_.end(),
      [](const StatusReport& s) { return s.run == 5 && s.state == AgentState::kStarting; });
  const auto ready_status =
      std::find_if(transport.statuses_.begin(), transport.statuses_.end(),
                   [](const StatusReport& s) { return s.state == AgentState::kReady; });
  EXPECT_LT(spec_status - transport.statuses_.begin(), ready_status - transport.statuses_.begin());
  serving.logic.on_sensing(sensing(5, 2), kWorld);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return !t.commands_.empty(); }));
  EXPECT_EQ(transport.commands_[0].step, 2);
  EXPECT_EQ(serving.join(), 0);
}

// A world's sensing writer matched before its spec (the endpoints open at the start) counts
// for the watch: when it goes afterwards, the world left.
TEST(AgentLogic, AWorldMatchedBeforeItsSpecIsWatchedFromTheSpec) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.open_; }));
  serving.logic.on_sensing_matched(1);
  make_ready(serving, transport, 5);
  serving.logic.on_sensing_matched(0);  // its writer went, no goodbye heard
  EXPECT_EQ(serving.wait_exit(), 0);
}

// Before a spec no world is served: a writer that matched and went then (another run's world,
// gone) is not this agent's world leaving.
TEST(AgentLogic, AWriterGoneBeforeTheSpecIsNoWorldLeaving) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  ASSERT_TRUE(transport.wait([](const MemoryTransport& t) { return t.open_; }));
  serving.logic.on_sensing_matched(1);
  serving.logic.on_sensing_matched(0);
  // Past the goodbye grace (WorldWatch::kGoodbyeGrace) and a few main-loop polls.
  std::this_thread::sleep_for(WorldWatch::kGoodbyeGrace + std::chrono::milliseconds(300));
  EXPECT_EQ(serving.code.load(), -1);  // still waiting for its spec
  make_ready(serving, transport, 5);
  EXPECT_EQ(serving.code.load(), -1);
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, SensingBeforeTheSpecIsIgnored) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  serving.logic.on_sensing(sensing(5, 1), kWorld);
  EXPECT_TRUE(transport.commands_.empty());
  EXPECT_EQ(serving.logic.counters().rejected, 0u);
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, LeavesWhenTheWorldSaysTheRunIsOverOrGoes) {
  {
    MemoryTransport transport;
    Serving serving(options_for_run(5), transport);
    make_ready(serving, transport, 5);
    serving.logic.on_spec(spec_of_run(5, Mode::kLockstep, /*finished=*/true), kStranger);
    EXPECT_EQ(serving.logic.counters().rejected, 1u);  // not the world's word
    serving.logic.on_spec(spec_of_run(5, Mode::kLockstep, /*finished=*/true), kWorld);
    EXPECT_EQ(serving.wait_exit(), 0);
  }
  {
    MemoryTransport transport;
    Serving serving(options_for_run(5), transport);
    make_ready(serving, transport, 5);
    serving.logic.on_sensing_matched(1);
    serving.logic.on_participant_gone(kStranger, /*dropped=*/false);  // someone else left
    serving.logic.on_participant_gone(kWorld, /*dropped=*/false);     // the world left
    EXPECT_EQ(serving.wait_exit(), 0);
  }
}

TEST(AgentLogic, AWorldCutOffIsWaitedForThenGivenUp) {
  AgentLogicOptions options = options_for_run(5);
  options.world_lost_timeout_s = 0.2;
  MemoryTransport transport;
  Serving serving(options, transport);
  make_ready(serving, transport, 5);
  serving.logic.on_sensing_matched(1);
  serving.logic.on_sensing_matched(0);
  serving.logic.on_participant_gone(kWorld, /*dropped=*/true);  // lease expired
  EXPECT_EQ(serving.wait_exit(), 1);
}

TEST(AgentLogic, AWorldFallenSilentIsWaitedForWhileItsWritersStayMatched) {
  // Participants have no lease: a cut-off world shows as its spec writer's liveliness
  // lapsing while its sensing writer stays matched. A stranger's lapse says nothing; the world
  // heard again keeps the agent serving; silent past the timeout, the agent gives up (exit 1).
  AgentLogicOptions options = options_for_run(5);
  options.world_lost_timeout_s = 1.0;
  MemoryTransport transport;
  Serving serving(options, transport);
  make_ready(serving, transport, 5);
  serving.logic.on_sensing_matched(1);
  serving.logic.on_spec_liveliness(kStranger, false);
  serving.logic.on_spec_liveliness(kWorld, false);
  serving.logic.on_spec_liveliness(kWorld, true);  // back at once
  // Past the timeout of the silence that ended: still serving.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_EQ(serving.code.load(), -1);
  serving.logic.on_spec_liveliness(kWorld, false);
  EXPECT_EQ(serving.wait_exit(), 1);
}

TEST(AgentLogic, ABrokenLawFailsTheAgentNamingTheStep) {
  struct Throws : Controller {
    Twist command(const SensingRound&) override { throw std::runtime_error("law exploded"); }
  };
  struct WrongShape : Controller {
    Twist command(const SensingRound&) override {
      Twist twist;
      twist.v = Eigen::VectorXd::Zero(2);  // d is 3
      return twist;
    }
  };
  struct NotFinite : Controller {
    Twist command(const SensingRound&) override {
      Twist twist;
      twist.v = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
      return twist;
    }
  };
  const std::vector<ControllerFactory> factories = {
      [](const AgentSpec&) { return std::make_unique<Throws>(); },
      [](const AgentSpec&) { return std::make_unique<WrongShape>(); },
      [](const AgentSpec&) { return std::make_unique<NotFinite>(); }};
  for (const ControllerFactory& factory : factories) {
    AgentLogicOptions options = options_for_run(5);
    options.controllers = factory;
    MemoryTransport transport;
    Serving serving(options, transport);
    make_ready(serving, transport, 5);
    serving.logic.on_sensing(sensing(5, 17), kWorld);
    EXPECT_TRUE(transport.commands_.empty());
    EXPECT_EQ(serving.wait_exit(), 1);
  }
}

TEST(AgentLogic, TwistShapes) {
  const AgentSpec spec = two_neighbour_spec();
  Twist twist;
  twist.v = Eigen::Vector3d(1, 2, 3);
  EXPECT_NO_THROW(require_twist_shape(twist, spec));  // no attitude control
  twist.w = Eigen::Vector3d(0, 0, 1);
  EXPECT_NO_THROW(require_twist_shape(twist, spec));
  twist.w = Eigen::VectorXd::Zero(1);
  EXPECT_THROW(require_twist_shape(twist, spec), InputError);
  AgentSpec planar = spec;
  planar.dimension = 2;
  twist.v = Eigen::Vector2d(1, 2);
  EXPECT_NO_THROW(require_twist_shape(twist, planar));
  twist.v(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(require_twist_shape(twist, planar), InputError);
}

TEST(AgentLogic, AFactoryThatRefusesOrMakesNothingIsBadInput) {
  for (int refuse = 0; refuse < 2; ++refuse) {
    AgentLogicOptions options = options_for_run(5);
    options.controllers = [refuse](const AgentSpec&) -> std::unique_ptr<Controller> {
      if (refuse) throw InputError("this law implements (8) only");
      return nullptr;
    };
    MemoryTransport transport;
    Serving serving(options, transport);
    serving.logic.on_spec(spec_of_run(5), kWorld);
    EXPECT_EQ(serving.wait_exit(), 2);
    EXPECT_NE(serving.error.find(refuse ? "(8) only" : "made no controller"), std::string::npos)
        << serving.error;
    EXPECT_FALSE(transport.has_status(AgentState::kReady));  // no run was started
  }
}

TEST(AgentLogic, TheFilterDropsRoundsUncounted) {
  AgentLogicOptions options = options_for_run(5);
  options.sensing_filter = [](const SensingRound& round) { return round.step % 2 == 0; };
  MemoryTransport transport;
  Serving serving(options, transport);
  make_ready(serving, transport, 5);
  for (long step = 1; step <= 4; ++step) serving.logic.on_sensing(sensing(5, step), kWorld);
  ASSERT_EQ(transport.commands_.size(), 2u);
  EXPECT_EQ(transport.commands_[0].step, 2);
  EXPECT_EQ(transport.commands_[1].step, 4);
  EXPECT_EQ(serving.logic.counters().rejected, 0u);
  EXPECT_EQ(serving.join(), 0);
}

TEST(AgentLogic, KeepsItsLivelinessAndSaysWhenItLeaves) {
  MemoryTransport transport;
  Serving serving(options_for_run(5), transport);
  make_ready(serving, transport, 5);
  EXPECT_TRUE(transport.wait([](const MemoryTransport& t) { return t.asserted_ >= 2; }));
  EXPECT_EQ(serving.join(), 0);
  serving.logic.leave();
  EXPECT_EQ(transport.statuses_.back().state, AgentState::kStopping);
  EXPECT_FALSE(transport.open_);
  for (const StatusReport& s : transport.statuses_) EXPECT_EQ(s.agent, 0);
  EXPECT_GT(transport.statuses_.back().pid, 0);
}

}  // namespace
}  // namespace sextant::agent
