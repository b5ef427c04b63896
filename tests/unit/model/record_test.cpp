// Run outputs: the error measures (bearing error 0 at the target and 2 at its point reflection,
// |R - I|_F = 2 sqrt(2) |sin(theta / 2)|), the minimum distance, the chordal mean, the Thm 12
// condition (law (8) applied exactly only: the |delta(t)| <= |delta(0)| its proof needs fails
// under law (19), bearing noise, faults and a realtime run's latency),
// the Assumption 2 entry of the summary, and the files of RunRecorder (17 significant digits
// read back exactly).
#include "sextant/model/record.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "sextant/model/simulator.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

namespace fs = std::filesystem;
using testing::random_configuration;
using testing::random_rotation;

Scenario target_scenario(std::mt19937_64& rng, int d, Law law, const Eigen::MatrixXd& Q) {
  const Formation f = testing::random_rigid_formation(rng, d, 5, 1);
  const Configuration p = (Q * f.positions * 1.7).colwise() + Eigen::VectorXd::Ones(d);
  return testing::make_scenario(f, law, p, std::vector<Eigen::MatrixXd>(5, Q), 0.01, 0.1);
}

TEST(Unit, RecordErrorsVanishAtTheTargetAndAreTwoAtItsReflection) {
  std::mt19937_64 rng(901);
  for (int d : {2, 3}) {
    for (Law law : {Law::kGlobal, Law::kFrameless}) {
      const Eigen::MatrixXd Q =
          law == Law::kFrameless ? random_rotation(rng, d, M_PI) : Eigen::MatrixXd::Identity(d, d);
      const Scenario s = target_scenario(rng, d, law, Q);
      WorldState x{s.initial_positions, s.initial_orientations};
      FormationErrors e = formation_errors(s, x);
      EXPECT_LT(e.bearing, 1e-14);
      EXPECT_LT(e.sync, 1e-14);
      // The point reflection reverses every bearing: |-g - g| = 2.
      x.positions = (-x.positions).colwise() + 2.0 * centroid(x.positions);
      e = formation_errors(s, x);
      EXPECT_NEAR(e.bearing, 2.0, 1e-12);
    }
  }
}

TEST(Unit, RecordSyncErrorIsTheChordalDistanceOfTheWorstPair) {
  // |R - I|_F^2 = 2 tr(I - R) = 8 sin^2(theta / 2) for a rotation by theta (d = 2, 3).
  std::mt19937_64 rng(902);
  for (int d : {2, 3}) {
    const Scenario s = target_scenario(rng, d, Law::kFrameless, Eigen::MatrixXd::Identity(d, d));
    WorldState x{s.initial_positions, s.initial_orientations};
    const double theta = 0.9;
    Eigen::VectorXd w = Eigen::VectorXd::Zero(twist_dimension(d));
    w(0) = theta;
    x.orientations[3] = rotation_exp(w, d);
    EXPECT_NEAR(formation_errors(s, x).sync, 2.0 * std::sqrt(2.0) * std::sin(theta / 2), 1e-14);
  }
}

TEST(Unit, RecordMinimumDistanceAndChordalMean) {
  std::mt19937_64 rng(903);
  const Configuration p = random_configuration(rng, 3, 9);
  double best = 1e300;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      if (i != j) best = std::min(best, (p.col(i) - p.col(j)).norm());
    }
  }
  EXPECT_EQ(min_pairwise_distance(p), best);
  for (int d : {2, 3}) {
    const Eigen::MatrixXd R = random_rotation(rng, d, M_PI);
    EXPECT_LT((mean_orientation({R, R, R}) - R).norm(), 1e-14);
    // Symmetric perturbations R exp(+w), R exp(-w) average to R.
    const Eigen::VectorXd w = 0.3 * testing::random_unit(rng, twist_dimension(d));
    const Eigen::MatrixXd mean =
        mean_orientation({R * rotation_exp(w, d), R * rotation_exp(-w, d)});
    EXPECT_LT((mean - R).norm(), 1e-14);
  }
}

TEST(Unit, RecordTheorem12ConditionAtTheTarget) {
  std::mt19937_64 rng(904);
  const Scenario s = target_scenario(rng, 3, Law::kGlobal, Eigen::MatrixXd::Identity(3, 3));
  const WorldState x{s.initial_positions, s.initial_orientations};
  const CollisionCondition c = collision_condition(s, x);
  EXPECT_LT(c.delta0, 1e-12);
  EXPECT_NEAR(c.bound, min_pairwise_distance(s.initial_positions) / std::sqrt(5.0), 1e-12);
  EXPECT_TRUE(c.satisfied);
  // At the point reflection |delta(0)| = 2 |r*| = 2 sqrt(n) s, beyond the bound (17).
  WorldState reflected = x;
  reflected.positions = (-x.positions).colwise() + 2.0 * centroid(x.positions);
  const CollisionCondition r = collision_condition(s, reflected);
  EXPECT_NEAR(r.delta0, 2.0 * std::sqrt(5.0) * scale(x.positions), 1e-10);
  EXPECT_FALSE(r.satisfied);
}

// max_t |delta(t)| / |delta(0)| over a run, delta = p - target.
double error_growth(const Scenario& s, const Configuration& target) {
  const double initial = (s.initial_positions - target).norm();
  double worst = initial;
  simulate(s, [&](long, double, const WorldState& x) {
    worst = std::max(worst, (x.positions - target).norm());
    return true;
  });
  return worst / initial;
}

TEST(Unit, RecordTheorem12ProofStepHoldsUnderLaw8ButNotUnderLaw19) {
  // The proof of Thm 12 rests on |delta(t)| <= |delta(0)|, from V-dot <= 0 in (12) for law (9).
  // Under law (19) the attitudes synchronise first, and until then the input h(t) of (21) moves
  // the agents, even when they start near the target of Def. 8 (Q* is the attitudes' common
  // limit; (20b) does not depend on the positions, so a first run gives it).
  std::mt19937_64 rng(906);
  int law19_grew = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const int d = 3, n = 5;
    const Formation f = testing::random_rigid_formation(rng, d, n, 2);
    const Eigen::MatrixXd Q_c = random_rotation(rng, d, M_PI);
    std::vector<Eigen::MatrixXd> Q;
    for (int i = 0; i < n; ++i) Q.push_back(Q_c * random_rotation(rng, d, 80.0 * M_PI / 180.0));
    Scenario s19 =
        testing::make_scenario(f, Law::kFrameless, f.positions, Q, 0.01, 20.0, Integrator::kRk4);
    const SimulationResult first = simulate(s19, nullptr);
    ASSERT_LT(formation_errors(s19, first.final_state).sync, 1e-4) << trial;
    const Eigen::MatrixXd Q_star = mean_orientation(first.final_state.orientations);
    const auto near_target = [&](const Bearings& g) {
      const Configuration p =
          target_formation(f.graph, g, centroid(f.positions), scale(f.positions)).positions;
      return Configuration(p + 0.02 * random_configuration(rng, d, n));
    };
    // Law (19) from near p* of Def. 8 (centroid and scale are invariant, Thm 13).
    s19.initial_positions = near_target(Q_star * f.bearings);
    const Configuration target19 =
        target_formation(f.graph, Q_star * f.bearings, centroid(s19.initial_positions),
                         scale(s19.initial_positions))
            .positions;
    if (error_growth(s19, target19) > 2.0) ++law19_grew;
    // Law (8) from near p* of Def. 7: never farther than at the start.
    const Configuration start8 = near_target(f.bearings);
    const Scenario s8 = testing::make_scenario(f, Law::kGlobal, start8, testing::identities(d, n),
                                               0.01, 20.0, Integrator::kRk4);
    const Configuration target8 =
        target_formation(f.graph, f.bearings, centroid(start8), scale(start8)).positions;
    EXPECT_LE(error_growth(s8, target8), 1.0 + 1e-9) << trial;
  }
  EXPECT_GE(law19_grew, 3);  // seen: all 6, by 2.6 to 9.4 times
}

TEST(Unit, RecordTheorem12ConditionAppliesToLaw8Only) {
  std::mt19937_64 rng(907);
  const fs::path dir = fs::path("/tmp") / ("sextant-record-thm12-" + std::to_string(getpid()));
  fs::remove_all(dir);
  for (Law law : {Law::kGlobal, Law::kFrameless}) {
    const Scenario s = target_scenario(rng, 3, law, Eigen::MatrixXd::Identity(3, 3));
    const WorldState x{s.initial_positions, s.initial_orientations};
    const CollisionCondition c = collision_condition(s, x);
    EXPECT_EQ(c.applies, law == Law::kGlobal);
    EXPECT_EQ(c.reason.empty(), law == Law::kGlobal);
    nlohmann::json summary;
    {
      RunRecorder recorder(s, (dir / law_name(law)).string(), "sim");
      recorder.observe(0, 0.0, x, true);
      summary = recorder.finish(x, 0);
    }
    const nlohmann::json& thm12 = summary["collision_condition"];
    EXPECT_EQ(thm12.value("theorem", ""), "Zhao & Zelazo Thm 12");
    if (law == Law::kGlobal) {
      EXPECT_TRUE(thm12.at("applies").get<bool>());
      EXPECT_TRUE(thm12.at("satisfied").get<bool>());  // at the target, delta(0) = 0
      EXPECT_LT(thm12.at("delta0").get<double>(), 1e-12);
      EXPECT_GT(thm12.at("bound").get<double>(), 0.0);
    } else {
      EXPECT_FALSE(thm12.at("applies").get<bool>());
      EXPECT_FALSE(thm12.contains("satisfied"));
      EXPECT_NE(thm12.value("reason", "").find("law (8)/(9) only"), std::string::npos) << thm12;
    }
    // The file says the same.
    std::ifstream in(dir / law_name(law) / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(in).at("collision_condition"), thm12);
  }
  fs::remove_all(dir);
}

TEST(Unit, RecordTheorem12ConditionDoesNotApplyWhenLaw8IsNotAppliedExactly) {
  // Thm 12's proof needs |delta(t)| <= |delta(0)| from V-dot <= 0 of (12), i.e. law (8) of the
  // true bearings applied at once by every agent: bearing noise, every kind of fault and a
  // realtime run (commands act after the transport's latency) void it, each with its reason.
  std::mt19937_64 rng(909);
  const Scenario plain = target_scenario(rng, 3, Law::kGlobal, Eigen::MatrixXd::Identity(3, 3));
  const WorldState x{plain.initial_positions, plain.initial_orientations};
  ASSERT_TRUE(collision_condition(plain, x).applies);
  ASSERT_TRUE(collision_condition(plain, x, 0.0, false).reason.empty());
  struct Case {
    std::string name;
    std::function<void(Scenario&)> change;
    bool realtime;
    std::string says;  // in the reason
  };
  const std::vector<Case> cases = {
      {"noise", [](Scenario& s) { s.noise.bearing_std_rad = 0.01; }, false, "noise"},
      {"kill",
       [](Scenario& s) {
         s.faults.push_back(KillFault{1, 0.05, std::nullopt});
       },
       false, "killed or frozen"},
      {"freeze",
       [](Scenario& s) {
         s.faults.push_back(FreezeFault{1, 0.0, 0.05});
       },
       false, "killed or frozen"},
      {"drop",
       [](Scenario& s) {
         DropFault drop;
         drop.until = 0.05;
         drop.probability = 0.5;
         s.faults.push_back(drop);
       },
       false, "dropped"},
      {"delay",
       [](Scenario& s) {
         DelayFault delay;
         delay.until = 0.05;
         delay.delay_ms = 20.0;
         s.faults.push_back(delay);
       },
       false, "act late"},
      {"realtime", [](Scenario&) {}, true, "act late"},
  };
  for (const Case& c : cases) {
    Scenario s = plain;
    c.change(s);
    const CollisionCondition thm12 = collision_condition(s, x, 0.0, c.realtime);
    EXPECT_FALSE(thm12.applies) << c.name;
    EXPECT_NE(thm12.reason.find("|delta(t)| <= |delta(0)|"), std::string::npos) << c.name;
    EXPECT_NE(thm12.reason.find(c.says), std::string::npos) << c.name << ": " << thm12.reason;
  }
  // The summary of a realtime run says so too, without `satisfied`.
  const fs::path dir = fs::path("/tmp") / ("sextant-record-thm12-rt-" + std::to_string(getpid()));
  fs::remove_all(dir);
  nlohmann::json summary;
  {
    RunRecorder recorder(plain, dir.string(), "realtime");
    recorder.observe(0, 0.0, x, true);
    summary = recorder.finish(x, 0);
  }
  EXPECT_FALSE(summary["collision_condition"].at("applies").get<bool>());
  EXPECT_FALSE(summary["collision_condition"].contains("satisfied"));
  fs::remove_all(dir);
}

TEST(Unit, RecordSummaryStatesAssumption2ForEachLaw) {
  // summary.json "assumption_2": certified for law (19) attitudes within a quarter turn of one
  // attitude, not certified (with min_eigenvalue <= 0) when two are a half turn apart, and
  // "applies": false for law (8).
  std::mt19937_64 rng(908);
  const fs::path dir =
      fs::path("/tmp") / ("sextant-record-assumption2-" + std::to_string(getpid()));
  fs::remove_all(dir);
  struct Case {
    std::string name;
    Law law;
    double second_angle;  // angle of agent 1 about z relative to the others
  };
  for (const Case& c : {Case{"global", Law::kGlobal, M_PI}, Case{"cone", Law::kFrameless, 1.2},
                        Case{"half_turn", Law::kFrameless, M_PI}}) {
    SCOPED_TRACE(c.name);
    Scenario s = target_scenario(rng, 3, c.law, Eigen::MatrixXd::Identity(3, 3));
    s.initial_orientations[1] = so3_exp(c.second_angle * Eigen::Vector3d::UnitZ());
    const WorldState x{s.initial_positions, s.initial_orientations};
    nlohmann::json summary;
    {
      RunRecorder recorder(s, (dir / c.name).string(), "sim");
      recorder.observe(0, 0.0, x, true);
      summary = recorder.finish(x, 0);
    }
    const nlohmann::json& a2 = summary.at("assumption_2");
    EXPECT_EQ(a2.at("applies").get<bool>(), c.law == Law::kFrameless);
    EXPECT_NE(a2.at("reference").get<std::string>().find("Assumption 2"), std::string::npos);
    if (c.law == Law::kGlobal) {
      EXPECT_FALSE(a2.contains("certified"));
      EXPECT_FALSE(a2.at("reason").get<std::string>().empty());
    } else {
      const bool cone = c.name == "cone";
      EXPECT_EQ(a2.at("certified").get<bool>(), cone);
      // The others sit at the identity: the best Q_0 is halfway, at cos(angle / 2).
      EXPECT_NEAR(a2.at("min_eigenvalue").get<double>(), std::cos(c.second_angle / 2), 1e-12);
    }
    std::ifstream in(dir / c.name / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(in).at("assumption_2"), a2);
  }
  fs::remove_all(dir);
}

TEST(Unit, RecordFilesFollowTheContractAndReadBackExactly) {
  std::mt19937_64 rng(905);
  const fs::path dir = fs::path("/tmp") / ("sextant-record-test-" + std::to_string(getpid()));
  fs::remove_all(dir);
  for (int d : {2, 3}) {
    Scenario s = target_scenario(rng, d, Law::kFrameless, random_rotation(rng, d, 1.0));
    s.record_every = 3;
    // Awkward doubles: a faithful writer needs all 17 digits.
    WorldState x{s.initial_positions, s.initial_orientations};
    x.positions(0, 0) = 1.0 / 3.0;
    x.positions(1, 1) = 0.1 + 0.2;
    x.positions(0, 2) = -M_PI * 1e-7;
    const fs::path out = dir / std::to_string(d);
    {
      RunRecorder recorder(s, out.string(), "sim");
      for (long step = 0; step <= 10; ++step) {
        recorder.observe(step, step * s.dt, x, step == 10);
      }
      recorder.event({{"event", "test"}}, 0.05);
      const nlohmann::json summary = recorder.finish(x, 10);
      EXPECT_EQ(summary.value("steps", 0L), 10);
      EXPECT_EQ(summary.value("centroid_drift", 1.0), 0.0);
      EXPECT_EQ(summary.value("scale_drift", 1.0), 0.0);
    }
    std::ifstream csv(out / "trajectory.csv");
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "t,agent,px,py,pz,qw,qx,qy,qz");
    std::vector<double> times;
    int rows = 0;
    while (std::getline(csv, line)) {
      std::stringstream in(line);
      std::string field;
      std::vector<double> v;
      while (std::getline(in, field, ',')) v.push_back(std::stod(field));
      ASSERT_EQ(v.size(), 9u);
      const int i = static_cast<int>(v[1]);
      if (i == 0) times.push_back(v[0]);
      for (int a = 0; a < d; ++a) EXPECT_EQ(v[2 + a], x.positions(a, i));
      if (d == 2) {
        EXPECT_EQ(v[4], 0.0);
      }
      const Eigen::Vector4d q = quaternion_from_rotation(lift_to_3d(x.orientations[i]));
      for (int a = 0; a < 4; ++a) EXPECT_EQ(v[5 + a], q(a));
      ++rows;
    }
    // Steps 0, 3, 6, 9 (record_every) and the last, 10.
    ASSERT_EQ(times.size(), 5u);
    EXPECT_EQ(rows, 5 * s.agents());
    EXPECT_EQ(times.front(), 0.0);
    EXPECT_EQ(times.back(), 10 * s.dt);
    std::ifstream events(out / "events.jsonl");
    std::getline(events, line);
    const nlohmann::json event = nlohmann::json::parse(line);
    EXPECT_EQ(event.value("event", ""), "test");
    EXPECT_EQ(event.value("t", 0.0), 0.05);
    std::ifstream summary_file(out / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(summary_file);
    for (const char* key : {"converged", "final_bearing_error", "final_sync_error",
                            "centroid_drift", "scale_drift", "steps", "agents", "mode"}) {
      EXPECT_TRUE(summary.contains(key)) << key;
    }
    EXPECT_EQ(summary.value("mode", ""), "sim");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sextant
