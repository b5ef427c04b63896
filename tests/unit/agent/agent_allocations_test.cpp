// What an agent's answer to a sensing sample costs beside the middleware (issue 20, "the floor
// at 256"): AgentLogic::on_sensing through a transport in memory, the sample decoded by the
// DDS transport's own conversion (convert.h), counted by this program's malloc
// and by its pthread_mutex_lock (which the agent library, linked into it, calls for every
// std::mutex it locks). In steady state a sample allocates nothing and locks nothing, as the
// bare echo of dds_bench (RawFanOut), which sets the step of a Command it holds and writes it. The path the agent took before (a fresh
// round and a fresh twist per sample, still there as the value-returning functions) is counted
// beside it, in the same run, for docs/performance.md.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "agent_logic.h"
#include "sextant/dds/convert.h"

#include "support/counting_malloc.h"

namespace sextant::agent {
namespace {

constexpr std::chrono::seconds kPatience{20};
const ParticipantId kWorld{1, 2, 3};

using sextant::testing::allocations_of;
using sextant::testing::Counts;
using sextant::testing::counts_of;

/// Keeps the last command in storage of its own (copied, not allocated once it has the shape).
class CountingTransport : public AgentTransport {
 public:
  void publish_status(const StatusReport& status) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ready_ = ready_ || status.state == AgentState::kReady;
    changed_.notify_all();
  }
  void assert_liveliness() override {}
  void open_control(Mode) override {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }
  void close_control() override {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = false;
  }
  bool control_matched() const override { return true; }
  bool write_command(std::uint64_t, long step, int, const Twist& twist, double) override {
    // The sensing thread only (the test's): no lock, as the DDS transport's writer takes none
    // of Sextant's.
    last_.v = twist.v;
    last_.w = twist.w;
    last_step_ = step;
    ++written_;
    return true;
  }
  /// The run is served: the control endpoints are open (they are from the logic's start) and
  /// the spec's run armed (its READY follows that).
  bool wait_ready() {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, kPatience, [&] { return open_ && ready_; });
  }
  Twist last_;
  long last_step_ = -1;
  long written_ = 0;

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  bool open_ = false;
  bool ready_ = false;
};

class Sample : public ReceivedSensing {
 public:
  explicit Sample(const msg::Sensing& sample) : sample_(sample) {}
  void decode(const AgentSpec& spec, std::uint64_t run, SensingRound& round) const override {
    dds::from_message(sample_, spec, run, round);
  }

 private:
  const msg::Sensing& sample_;
};

/// An agent of six neighbours (the benchmark formation's agents have about as many), d = 3.
AgentSpec six_neighbour_spec(Law law) {
  AgentSpec spec;
  spec.agent = 0;
  spec.dimension = 3;
  spec.law = law;
  for (int j = 1; j <= 6; ++j) {
    spec.targets.push_back({j, Eigen::Vector3d(std::cos(j), std::sin(j), 0.1 * j).normalized()});
  }
  return spec;
}

std::vector<NeighbourMeasurement> measurements_of(const AgentSpec& spec) {
  std::vector<NeighbourMeasurement> all;
  for (const TargetBearing& t : spec.targets) {
    NeighbourMeasurement m;
    m.neighbour = t.neighbour;
    m.g_B = (t.g_star + Eigen::Vector3d(0.05, -0.02, 0.01)).normalized();
    m.R_B_Bj = Eigen::AngleAxisd(0.1 * t.neighbour, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    all.push_back(m);
  }
  return all;
}

struct PerSample {
  double sextant = 0.0;  // AgentLogic::on_sensing, as the agent runs it now
  double locks = 0.0;    // ... the mutexes it locks
  double before = 0.0;   // the value-returning decode and law the agent called before
  double echo = 0.0;     // the bare echo's callback (without its DDS write)
  long written = 0;
};

/// The compass attitude R_W_B a sample carries: one for the global law (8), none for law (19).
Eigen::MatrixXd compass_of(Law law) {
  if (law != Law::kGlobal) return Eigen::MatrixXd();
  return Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

PerSample measure(Law law, int samples) {
  const std::uint64_t run = 5;
  const AgentSpec spec = six_neighbour_spec(law);
  const Eigen::MatrixXd compass = compass_of(law);
  msg::Sensing message;
  dds::fill_message(message, 0, run, 0, 0, 0.0, 3, measurements_of(spec), compass);

  CountingTransport transport;
  AgentLogicOptions options;
  options.agent = 0;
  options.run = run;
  AgentLogic logic(options, transport);
  std::atomic<bool> stop{false};
  std::thread main_loop([&] { logic.run(stop); });
  logic.on_spec(SpecReceived{spec, 7, run, Mode::kLockstep, false}, kWorld);
  PerSample result;
  if (!transport.wait_ready()) {
    ADD_FAILURE() << "the logic never served the spec's run";
  } else {
    long step = 0;
    auto answer = [&] {
      message.step(++step);
      logic.on_sensing(Sample(message), kWorld);
    };
    for (int k = 0; k < 3; ++k) answer();  // the round, the answer and the law take their shape
    const Counts counts = counts_of([&] {
      for (int k = 0; k < samples; ++k) answer();
    });
    result.sextant = static_cast<double>(counts.allocations) / samples;
    result.locks = static_cast<double>(counts.locks) / samples;
    result.written = transport.written_;
    EXPECT_EQ(transport.last_step_, step);

    // Before: a fresh SensingRound per sample and the law's value-returning form.
    std::unique_ptr<Controller> controller = paper_controller(spec);
    result.before = static_cast<double>(allocations_of([&] {
                      for (int k = 0; k < samples; ++k) {
                        const SensingRound round = dds::from_message(message, spec, run);
                        const Twist twist = controller->command(round);
                        require_twist_shape(twist, spec);
                      }
                    })) / samples;

    // The echo of RawFanOut: the step into the Command it keeps (then its DDS write).
    msg::Command echo;
    echo.agent(0);
    echo.run(1);
    echo.v_B({0.1, 0.2, 0.3});
    echo.w_B({0.4, 0.5, 0.6});
    result.echo = static_cast<double>(allocations_of([&] {
                    for (int k = 0; k < samples; ++k) echo.step(k);
                  })) / samples;
  }
  stop = true;
  main_loop.join();
  logic.leave();
  return result;
}

TEST(AgentAllocations, ASensingSampleAllocatesNothingInSteadyStateFramelessLaw) {
  if (!SEXTANT_COUNTS_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer (it keeps its own malloc)";
  const int samples = 1000;
  const PerSample p = measure(Law::kFrameless, samples);
  std::printf("allocations per sensing sample, law (19), 6 neighbours: agent %.2f (before %.2f),"
              " bare echo %.2f; mutex locks per sample: agent %.2f\n",
              p.sextant, p.before, p.echo, p.locks);
  EXPECT_EQ(p.written, samples + 3);  // every sample answered
  EXPECT_EQ(p.sextant, 0.0);
  EXPECT_EQ(p.locks, 0.0);
  EXPECT_EQ(p.echo, 0.0);
  EXPECT_GT(p.before, 0.0);  // the counter sees allocations where there are some
}

TEST(AgentAllocations, ASensingSampleAllocatesNothingInSteadyStateGlobalLaw) {
  if (!SEXTANT_COUNTS_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer (it keeps its own malloc)";
  const int samples = 1000;
  const PerSample p = measure(Law::kGlobal, samples);
  std::printf("allocations per sensing sample, law (8), 6 neighbours: agent %.2f (before %.2f)\n",
              p.sextant, p.before);
  EXPECT_EQ(p.written, samples + 3);
  EXPECT_EQ(p.sextant, 0.0);
  EXPECT_GT(p.before, 0.0);
}

TEST(AgentAllocations, TheLockCounterSeesAStdMutex) {
  // The lock count above can fail: a std::mutex locked by this program is counted.
  if (!SEXTANT_COUNTS_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer (it keeps its own malloc)";
  std::mutex mutex;
  const Counts counts = counts_of([&] {
    for (int k = 0; k < 10; ++k) std::lock_guard<std::mutex> lock(mutex);
  });
  EXPECT_EQ(counts.locks, 10);
}

TEST(AgentAllocations, TheAnswerIsTheLawsAnswer) {
  // The reused round and answer give the doubles of the value-returning law (what `sim` runs).
  const std::uint64_t run = 5;
  for (Law law : {Law::kFrameless, Law::kGlobal}) {
    const AgentSpec spec = six_neighbour_spec(law);
    const Eigen::MatrixXd compass = compass_of(law);
    msg::Sensing message;
    dds::fill_message(message, 0, run, 1, 0, 0.01, 3, measurements_of(spec), compass);
    CountingTransport transport;
    AgentLogicOptions options;
    options.agent = 0;
    options.run = run;
    AgentLogic logic(options, transport);
    std::atomic<bool> stop{false};
    std::thread main_loop([&] { logic.run(stop); });
    logic.on_spec(SpecReceived{spec, 7, run, Mode::kLockstep, false}, kWorld);
    ASSERT_TRUE(transport.wait_ready());
    logic.on_sensing(Sample(message), kWorld);
    logic.on_sensing(Sample(message), kWorld);
    stop = true;
    main_loop.join();
    const Twist expected = AgentController(spec).command(
        dds::from_message(message, spec, run).measurements, compass);
    EXPECT_EQ(transport.last_.v, expected.v);
    EXPECT_EQ(transport.last_.w, expected.w);
    logic.leave();
  }
}

}  // namespace
}  // namespace sextant::agent
