// What `sextant analyze --json` prints of a rigidity report (docs/rigidity.md, extended
// compatibly): lambda_{d+2} of Thm 11 is positive beside "rigid", 0 beside "not rigid", and
// null with the reason when it could not be resolved, never 0 beside "rigid".
#include "sextant/rigidity/framework_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/frameworks.h"

namespace sextant {
namespace {

TEST(FrameworkAnalysis, RigidityEigenvalueIsPositiveForRigidAndZeroForFlexibleFrameworks) {
  std::mt19937_64 rng(81);
  int rigid_seen = 0, flexible_seen = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int d = 2 + trial % 2;
    // Dense (d n <= 120) and sparse (beyond) analyses alike.
    const int n = trial % 4 == 0 ? 80 : 4 + trial % 9;
    const auto f = testing::random_framework(rng, d, n, trial % 4 == 0 ? 0.1 : 0.5);
    AnalysisOptions options;
    options.suggest = false;
    const FrameworkAnalysis a = analyze_framework(f.graph, f.positions, f.bearings, options);
    const nlohmann::json j = analysis_json(a);
    ASSERT_TRUE(j.contains("rigidity_eigenvalue"));
    if (j["infinitesimally_rigid"].get<bool>()) {
      ++rigid_seen;
      if (j["rigidity_eigenvalue"].is_null()) {
        EXPECT_FALSE(j.value("rigidity_eigenvalue_unresolved", "").empty()) << trial;
      } else {
        EXPECT_GT(j["rigidity_eigenvalue"].get<double>(), 0.0) << trial;
        EXPECT_FALSE(j.contains("rigidity_eigenvalue_unresolved")) << trial;
      }
    } else {
      ++flexible_seen;
      EXPECT_EQ(j["rigidity_eigenvalue"].get<double>(), 0.0) << trial;
    }
  }
  EXPECT_GT(rigid_seen, 5);
  EXPECT_GT(flexible_seen, 5);
}

TEST(FrameworkAnalysis, UnresolvedRigidityEigenvalueIsNullWithTheReason) {
  FrameworkAnalysis a;
  a.rigidity.rank = a.rigidity.required_rank = 5;
  a.rigidity.infinitesimally_rigid = true;
  a.rigidity.rigidity_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  a.rigidity.rigidity_eigenvalue_unresolved = "did not settle";
  const nlohmann::json j = analysis_json(a);
  EXPECT_TRUE(j["rigidity_eigenvalue"].is_null());
  EXPECT_EQ(j.value("rigidity_eigenvalue_unresolved", ""), "did not settle");
  const std::string text = analysis_report(a, Graph(4, {}));
  EXPECT_NE(text.find("not resolved: did not settle"), std::string::npos) << text;
}

}  // namespace
}  // namespace sextant
