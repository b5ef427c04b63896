// A run planned once: the scenario, the command line's overrides and SEXTANT_DOMAIN resolved
// into one plan, and the processes' command lines made from it (no process is started).
#include "sextant/plan/run_plan.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sextant/base/error.h"

namespace sextant::plan {
namespace {

const std::string kFig12 = std::string(SEXTANT_SOURCE_DIR) + "/deploy/scenarios/fig12_frameless_3d.yaml";

/// The value after `option` in `argv`, or "" when it is not there.
std::string after(const std::vector<std::string>& argv, const std::string& option) {
  const auto it = std::find(argv.begin(), argv.end(), option);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

/// A scenario of a chain of n agents in 2-D (any n), written into the test's directory.
std::string chain_scenario(int n) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("run_plan_test_" + std::to_string(n) + ".yaml"))
          .string();
  std::ofstream f(path);
  f << "formation:\n  dimension: 2\n  positions: [";
  for (int i = 0; i < n; ++i) f << (i ? ", " : "") << "[" << i << ", " << (i % 2) << "]";
  f << "]\n  edges: [";
  for (int i = 0; i + 1 < n; ++i) f << (i ? ", " : "") << "[" << i << ", " << i + 1 << "]";
  f << "]\nruntime: {domain: 7}\n";
  return path;
}

class RunPlanTest : public ::testing::Test {
 protected:
  void SetUp() override { ::unsetenv("SEXTANT_DOMAIN"); }
  void TearDown() override { ::unsetenv("SEXTANT_DOMAIN"); }
};

TEST_F(RunPlanTest, TheScenarioWithoutOverrides) {
  RunRequest request;
  request.scenario = kFig12;
  const RunPlan plan = resolve(request);
  EXPECT_EQ(plan.mode, Mode::kLockstep);
  EXPECT_EQ(plan.scenario.runtime.mode, Mode::kLockstep);
  EXPECT_EQ(plan.domain, 0);
  EXPECT_FALSE(plan.discovery_server);
  EXPECT_EQ(plan.topics, dds::TopicLayout::kShared);
  EXPECT_EQ(plan.start_timeout_s, 60.0);
  EXPECT_EQ(plan.scheduling.policy, launcher::Scheduling::Policy::kBatch);  // lockstep: batch
  EXPECT_NE(plan.run_id, 0u);
}

TEST_F(RunPlanTest, OverridesAndTheEnvironmentAreResolvedOnce) {
  RunRequest request;
  request.scenario = chain_scenario(5);
  EXPECT_EQ(resolve(request).domain, 7);  // the scenario's
  ::setenv("SEXTANT_DOMAIN", "12", 1);
  EXPECT_EQ(resolve(request).domain, 12);  // the environment's over the scenario's
  request.domain = 21;
  RunPlan plan = resolve(request);
  EXPECT_EQ(plan.domain, 21);  // the command line's over both
  EXPECT_EQ(plan.scenario.runtime.domain, 21);
  request.mode = Mode::kRealtime;
  plan = resolve(request);
  EXPECT_EQ(plan.scenario.runtime.mode, Mode::kRealtime);
  EXPECT_EQ(plan.scheduling.policy, launcher::Scheduling::Policy::kNormal);  // realtime: normal
  request.out = (std::filesystem::temp_directory_path() / "run_plan_test_out").string();
  request.world_program = "/bin/true";  // the programs are not beside this test
  request.agent_program = "/bin/true";
  plan = resolve(request);
  const launcher::RunPlan processes_of = processes(plan, request, "");
  // The world is told the plan's mode and domain: it resolves neither again.
  EXPECT_EQ(after(processes_of.world, "--mode"), "realtime");
  EXPECT_EQ(after(processes_of.world, "--domain"), "21");
  EXPECT_EQ(after(processes_of.world, "--run-id"), std::to_string(plan.run_id));
  ASSERT_EQ(processes_of.agents.size(), 5u);
  for (size_t i = 0; i < processes_of.agents.size(); ++i) {
    const auto& agent = processes_of.agents[i];
    EXPECT_EQ(after(agent, "--agent"), std::to_string(i));
    EXPECT_EQ(after(agent, "--domain"), "21");
    EXPECT_EQ(after(agent, "--run-id"), std::to_string(plan.run_id));
    EXPECT_EQ(after(agent, "--max-peer-id"), "0");
  }
  EXPECT_EQ(after(processes_of.world, "--max-peer-id"), "5");
  EXPECT_EQ(processes_of.world[0], "/bin/true");
  EXPECT_EQ(processes_of.agents[4][0], "/bin/true");
  EXPECT_EQ(processes_of.domain, 21);
  const Scenario world = world_scenario(request.scenario, after(processes_of.world, "--mode"),
                                        std::stoi(after(processes_of.world, "--domain")));
  EXPECT_EQ(world.runtime.mode, Mode::kRealtime);
  EXPECT_EQ(world.runtime.domain, 21);
}

TEST_F(RunPlanTest, ManyAgentsDiscoverThroughTheWorldOnTopicsOfTheirOwn) {
  RunRequest request;
  request.scenario = chain_scenario(80);
  request.out = (std::filesystem::temp_directory_path() / "run_plan_test_out").string();
  request.world_program = "/bin/true";  // the programs are not beside this test
  request.agent_program = "/bin/true";
  const RunPlan plan = resolve(request);
  EXPECT_TRUE(plan.discovery_server);  // above kDiscoveryServerAbove
  EXPECT_EQ(plan.topics, dds::TopicLayout::kPerAgent);
  EXPECT_EQ(plan.start_timeout_s, 80.0);
  const launcher::RunPlan p = processes(plan, request, "");
  EXPECT_EQ(after(p.world, "--discovery"), "server");
  EXPECT_EQ(after(p.agents[3], "--discovery"), "client");
  EXPECT_EQ(after(p.agents[3], "--topics"), "per-agent");
  // No process is given a participant lease: the profiles' infinite one holds at any n.
  for (const auto& agent : p.agents) {
    EXPECT_EQ(std::find(agent.begin(), agent.end(), "--participant-lease"), agent.end());
  }
  request.discovery = "simple";
  request.topics = "shared";
  EXPECT_FALSE(resolve(request).discovery_server);
  EXPECT_EQ(resolve(request).topics, dds::TopicLayout::kShared);
  // A secure run discovers by SIMPLE at any size (the 2.9.1 server carries no DDS-Security),
  // and asking for the server under --secure is bad input.
  request.secure = true;
  request.topics = "auto";
  request.discovery = "auto";
  const RunPlan secure = resolve(request);
  EXPECT_FALSE(secure.discovery_server);
  EXPECT_EQ(secure.topics, dds::TopicLayout::kPerAgent);
  const launcher::RunPlan sp = processes(secure, request, "/nonexistent-credentials");
  EXPECT_EQ(std::find(sp.world.begin(), sp.world.end(), "--discovery"), sp.world.end());
  request.discovery = "server";
  EXPECT_THROW(resolve(request), InputError);
}

TEST_F(RunPlanTest, ARequestThatCannotRunIsBadInput) {
  RunRequest request;
  request.scenario = kFig12;
  request.kill_processes = true;  // lockstep
  EXPECT_THROW(resolve(request), InputError);
  request.kill_processes = false;
  request.secure = true;
  request.topics = "shared";
  EXPECT_THROW(resolve(request), InputError);
  request.topics = "auto";
  EXPECT_EQ(resolve(request).topics, dds::TopicLayout::kPerAgent);  // secure: per agent
  request.agent_program = kFig12;  // not executable
  EXPECT_THROW(resolve(request), InputError);
  request.agent_program = "/bin/true";
  EXPECT_EQ(resolve(request).agent_program, "/bin/true");
  request.domain = 240;  // outside [0, 232]
  EXPECT_THROW(resolve(request), InputError);
  request.domain = std::nullopt;
  request.scenario = kFig12 + ".missing";
  EXPECT_THROW(resolve(request), InputError);
}

}  // namespace
}  // namespace sextant::plan
