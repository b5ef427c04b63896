#include "sextant/formats/scenario_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"
#include "yaml_fields.h"

namespace sextant {

namespace {

using yaml_fields::Fields;
using yaml_fields::kCoincidentTolerance;
using yaml_fields::kMaxCount;
using yaml_fields::kMaxDomain;
using yaml_fields::kMaxGain;
using yaml_fields::kMaxLength;
using yaml_fields::kMaxMilliseconds;
using yaml_fields::kMaxSeconds;
using yaml_fields::kPlanarTolerance;
using yaml_fields::kUnitNormTolerance;
using yaml_fields::radians;
using yaml_fields::rows_of;

// Without integration.record_every a run records at most about this many steps, and at most
// about kDefaultRecordedAgentSteps agent-rows (a row per agent per recorded step: 256 agents
// for 30 s at dt 0.01 write 750 rows, some 50 MB of CSV, not 3000), but at least
// kMinDefaultRecordedSteps steps.
constexpr long kDefaultRecordedSteps = 20000;
constexpr long kDefaultRecordedAgentSteps = 200000;
constexpr long kMinDefaultRecordedSteps = 100;

// `initial.positions: {random: ...}`, which is also the start of a scenario without
// initial.positions: uniform in [-spread, spread]^d around the target centroid.
struct RandomPositions {
  long seed = 1;
  double spread = 2.0;
};

// `initial.orientations: {random: ...}`: a random axis and an angle uniform in
// [0, max_angle_deg]. A scenario without initial.orientations starts at the identity.
struct RandomOrientations {
  long seed = 2;
  double max_angle_deg = 80.0;
};

void parse_initial(Fields& parent, Scenario& s) {
  const int d = s.dimension();
  const int n = s.agents();
  const Eigen::VectorXd center = centroid(s.formation.positions);
  bool random_positions = true;
  RandomPositions positions_draw;
  bool random_orientations = false;
  RandomOrientations orientations_draw;
  std::vector<Eigen::MatrixXd> orientations;

  if (parent.has("initial")) {
    Fields f(parent.get("initial"), parent.file(), "initial");
    if (f.has("positions")) {
      const YAML::Node node = f.get("positions");
      if (node.IsMap()) {
        Fields pf(node, f.file(), "initial.positions");
        Fields rf(pf.require("random"), f.file(), "initial.positions.random");
        positions_draw.seed =
            rf.integer("seed", positions_draw.seed, 0, std::numeric_limits<long>::max());
        positions_draw.spread = rf.number("spread", positions_draw.spread, 0.0, kMaxLength, true);
        rf.finish();
        pf.finish();
      } else {
        random_positions = false;
        s.initial_positions = rows_of(f, node, "initial.positions", d, yaml_fields::kMaxCoordinate);
        if (s.initial_positions.cols() != n) {
          f.fail("initial.positions", "needs one row per agent: " + std::to_string(n) +
                                          " agents, " + std::to_string(s.initial_positions.cols()) +
                                          " rows");
        }
      }
    }
    if (f.has("orientations")) {
      const YAML::Node node = f.get("orientations");
      if (node.IsMap()) {
        Fields of(node, f.file(), "initial.orientations");
        Fields rf(of.require("random"), f.file(), "initial.orientations.random");
        random_orientations = true;
        orientations_draw.seed =
            rf.integer("seed", orientations_draw.seed, 0, std::numeric_limits<long>::max());
        orientations_draw.max_angle_deg =
            rf.number("max_angle_deg", orientations_draw.max_angle_deg, 0.0, 180.0);
        rf.finish();
        of.finish();
      } else {
        const Eigen::MatrixXd q = rows_of(f, node, "initial.orientations", 4);
        if (q.cols() != n) {
          f.fail("initial.orientations", "needs one quaternion per agent: " + std::to_string(n) +
                                             " agents, " + std::to_string(q.cols()) + " rows");
        }
        for (int i = 0; i < n; ++i) {
          const std::string field = "initial.orientations[" + std::to_string(i) + "]";
          const double norm = q.col(i).norm();
          if (std::abs(norm - 1.0) > kUnitNormTolerance) {
            f.fail(field, "must be a unit quaternion [qw, qx, qy, qz] (norm " +
                              std::to_string(norm) + ")");
          }
          if (d == 3) {
            orientations.push_back(rotation_from_quaternion(q.col(i)));
          } else {
            try {
              orientations.push_back(planar_from_quaternion(q.col(i), kPlanarTolerance));
            } catch (const InputError&) {
              f.fail(field, "in 2-D an orientation must be a rotation about z (qx = qy = 0)");
            }
          }
        }
      }
    }
    f.finish();
  }

  if (random_positions) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(positions_draw.seed));
    std::uniform_real_distribution<double> u(-positions_draw.spread, positions_draw.spread);
    s.initial_positions.resize(d, n);
    for (int i = 0; i < n; ++i) {
      for (int a = 0; a < d; ++a) s.initial_positions(a, i) = center(a) + u(rng);
    }
  }
  if (orientations.empty()) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(orientations_draw.seed));
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, radians(orientations_draw.max_angle_deg));
    for (int i = 0; i < n; ++i) {
      if (!random_orientations || orientations_draw.max_angle_deg == 0.0) {
        orientations.push_back(Eigen::MatrixXd::Identity(d, d));
        continue;
      }
      const double angle = u(rng);
      if (d == 3) {
        Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
        orientations.push_back(so3_exp(angle * axis.normalized()));
      } else {
        const double sign = normal(rng) < 0.0 ? -1.0 : 1.0;
        orientations.push_back(so2_exp(sign * angle));
      }
    }
  }
  if (d != 2 && d != 3 && s.law == Law::kFrameless) {
    parent.fail("control.law", "frameless (19) needs dimension 2 or 3; use global (8)");
  }
  s.initial_orientations = std::move(orientations);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if ((s.initial_positions.col(i) - s.initial_positions.col(j)).norm() <=
          kCoincidentTolerance) {
        parent.fail("initial.positions", "agents " + std::to_string(i) + " and " +
                                             std::to_string(j) + " start at the same point");
      }
    }
  }
}

long default_record_every(const Scenario& s) {
  const long rows = std::clamp(kDefaultRecordedAgentSteps / std::max(1, s.agents()),
                               kMinDefaultRecordedSteps, kDefaultRecordedSteps);
  return std::max(1L, s.steps() / rows);
}

// `agent:` of a drop or delay fault may say -1 for every agent, as leaving it out does.
constexpr long kEveryAgent = -1;

Fault parse_fault(const YAML::Node& node, const std::string& file, int index, int agents) {
  const std::string path = "faults[" + std::to_string(index) + "]";
  Fields f(node, file, path);
  const double at = f.required_number("at", 0.0, kMaxSeconds);
  const bool kill = f.has("kill"), drop = f.has("drop"), delay = f.has("delay_ms"),
             freeze = f.has("freeze");
  if (kill + drop + delay + freeze != 1) {
    f.fail(path, "must have exactly one of kill, drop, delay_ms, freeze");
  }
  const auto until = [&] {
    const double t = f.required_number("until", 0.0, kMaxSeconds);
    if (t <= at) f.fail(f.name("until"), "must be after 'at'", f.get("until"));
    return t;
  };
  // Where a drop or delay acts: `topic:` and `agent:`, both optional.
  const auto target = [&](auto& fault) {
    fault.topic = f.choice_of("topic", fault.topic, kFaultTopics, fault_topic_name);
    const long agent = f.integer("agent", kEveryAgent, kEveryAgent, agents - 1);
    if (agent != kEveryAgent) fault.agent = static_cast<int>(agent);
  };
  Fault fault;
  if (kill) {
    KillFault k;
    k.at = at;
    k.agent = static_cast<int>(f.required_integer("kill", 0, agents - 1));
    if (f.has("restart_after")) {
      k.restart_after = f.required_number("restart_after", 0.0, kMaxSeconds);
    }
    fault = k;
  } else if (drop) {
    DropFault d;
    d.at = at;
    d.probability = f.required_number("drop", 0.0, 1.0);
    d.until = until();
    target(d);
    fault = d;
  } else if (delay) {
    DelayFault d;
    d.at = at;
    d.delay_ms = f.required_number("delay_ms", 0.0, kMaxMilliseconds);
    d.jitter_ms = f.number("jitter_ms", d.jitter_ms, 0.0, kMaxMilliseconds);
    d.until = until();
    target(d);
    fault = d;
  } else {
    FreezeFault z;
    z.at = at;
    z.agent = static_cast<int>(f.required_integer("freeze", 0, agents - 1));
    z.until = until();
    fault = z;
  }
  f.finish();
  return fault;
}

Scenario parse_scenario_node(const YAML::Node& root, const std::string& file) {
  Fields f(root, file, "");
  const Scenario defaults;  // every default of a field is its member's initialiser
  Scenario s;
  s.path = file;
  s.name = f.text("name", std::filesystem::path(file).stem().string());

  const YAML::Node formation = f.require("formation");
  if (formation.IsScalar()) {
    std::filesystem::path ref = formation.as<std::string>();
    if (ref.is_relative()) ref = std::filesystem::path(file).parent_path() / ref;
    s.formation = load_formation(ref.string());
  } else {
    s.formation = yaml_fields::parse_formation(formation, file, "formation");
  }

  if (f.has("control")) {
    Fields c(f.get("control"), file, "control");
    s.law = c.choice_of("law", defaults.law, kLaws, law_name);
    s.gains.position = c.number("gain", defaults.gains.position, 0.0, kMaxGain, true);
    // Documented default: the position gain, as given.
    s.gains.orientation = c.number("orientation_gain", s.gains.position, 0.0, kMaxGain, true);
    c.finish();
  }
  parse_initial(f, s);

  if (f.has("integration")) {
    Fields g(f.get("integration"), file, "integration");
    s.dt = g.number("dt", defaults.dt, 0.0, 1e3, true);
    s.duration = g.number("duration", defaults.duration, 0.0, 1e9, true);
    s.integrator = g.choice_of("method", defaults.integrator, kIntegrators, integrator_name);
    if (s.steps() < 1) g.fail("integration.duration", "must be at least one step dt");
    s.record_every =
        static_cast<int>(g.integer("record_every", default_record_every(s), 1, kMaxCount));
    g.finish();
  } else {
    s.record_every = static_cast<int>(default_record_every(s));
  }

  if (f.has("noise")) {
    Fields g(f.get("noise"), file, "noise");
    s.noise.bearing_std_rad = g.angle("bearing_std_deg", defaults.noise.bearing_std_rad, 0.0, 90.0);
    s.noise.orientation_std_rad =
        g.angle("orientation_std_deg", defaults.noise.orientation_std_rad, 0.0, 90.0);
    s.noise.seed = static_cast<std::uint64_t>(g.integer(
        "seed", static_cast<long>(defaults.noise.seed), 0, std::numeric_limits<long>::max()));
    g.finish();
  }
  if (f.has("runtime")) {
    Fields g(f.get("runtime"), file, "runtime");
    const RuntimeOptions& runtime = defaults.runtime;
    s.runtime.mode = g.choice_of("mode", runtime.mode, kModes, mode_name);
    s.runtime.rate_hz = g.number("rate_hz", runtime.rate_hz, 0.0, 100000.0, true);
    s.runtime.domain = static_cast<int>(g.integer("domain", runtime.domain, 0, kMaxDomain));
    s.runtime.step_timeout_s =
        g.number("step_timeout_s", runtime.step_timeout_s, 0.0, 3600.0, true);
    s.runtime.max_command_age_s =
        g.number("max_command_age_s", runtime.max_command_age_s, 0.0, 3600.0, true);
    g.finish();
  }
  if (f.has("convergence")) {
    Fields g(f.get("convergence"), file, "convergence");
    s.convergence_tolerance = g.number("tolerance", defaults.convergence_tolerance, 0.0, 2.0, true);
    g.finish();
  }
  if (f.has("faults")) {
    const YAML::Node list = f.get("faults");
    if (!list.IsSequence()) f.fail("faults", "must be a list", list);
    for (size_t k = 0; k < list.size(); ++k) {
      s.faults.push_back(parse_fault(list[k], file, static_cast<int>(k), s.agents()));
    }
  }
  f.finish();
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& path) { return parse_scenario_node(yaml_fields::load_yaml(path), path); }

Scenario parse_scenario_text(const std::string& text, const std::string& file) {
  return parse_scenario_node(yaml_fields::parse_yaml_text(text, file), file);
}

}  // namespace sextant
