#include "sextant/dds/convert.h"

#include <cmath>
#include <string>

#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"

namespace sextant::dds {

namespace {

bool all_finite(const std::vector<double>& values) {
  for (double x : values) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

std::vector<double> to_vector(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  // Column-major, like Eigen's storage: the same doubles in the same order.
  std::vector<double> out(static_cast<size_t>(m.size()));
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) out[c * m.rows() + r] = m(r, c);
  }
  return out;
}

void assign(std::vector<double>& out, const Eigen::Ref<const Eigen::MatrixXd>& m) {
  out.resize(static_cast<size_t>(m.size()));  // keeps the capacity: no allocation when it fits
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) out[c * m.rows() + r] = m(r, c);
  }
}

Eigen::VectorXd vector_of(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

[[noreturn]] void reject(const std::string& what) { throw InputError(what); }

void expect_numbers(const std::vector<double>& values, size_t size, const std::string& field) {
  if (values.size() != size) {
    reject(field + " has " + std::to_string(values.size()) + " numbers, expected " +
           std::to_string(size));
  }
  if (!all_finite(values)) reject(field + " holds a non-finite number");
}

/// As above with the field's name built only when the check fails (hot path: no allocation).
template <class Name>
void expect_numbers_lazy(const std::vector<double>& values, size_t size, const Name& field) {
  if (values.size() != size || !all_finite(values)) expect_numbers(values, size, field());
}

int rotation_coordinates(int d) { return d == 3 ? 3 : 1; }

}  // namespace

void require_fits_topics(const Scenario& scenario) {
  if (scenario.dimension() > msg::kMaxDimension) {
    throw InputError(scenario.path + ": formation.dimension: " +
                     std::to_string(scenario.dimension()) + " is more than the distributed " +
                     "runtime carries (at most " + std::to_string(msg::kMaxDimension) +
                     "); use `sextant sim`");
  }
  for (const AgentSpec& spec : agent_specs(scenario)) {
    if (static_cast<long>(spec.targets.size()) > msg::kMaxNeighbours) {
      throw InputError(scenario.path + ": formation.edges: agent " +
                       std::to_string(spec.agent) + " has " +
                       std::to_string(spec.targets.size()) + " neighbours, the sensing topic " +
                       "carries at most " + std::to_string(msg::kMaxNeighbours) +
                       "; use `sextant sim`");
    }
  }
}

msg::FormationSpec to_message(const AgentSpec& spec, int agents, std::uint64_t run, Mode mode) {
  msg::FormationSpec m;
  m.lockstep(mode == Mode::kLockstep);
  m.agent(spec.agent);
  m.run(run);
  m.agents(agents);
  m.dimension(spec.dimension);
  m.law(spec.law == Law::kGlobal ? msg::LAW_GLOBAL : msg::LAW_FRAMELESS);
  m.gain_position(spec.gains.position);
  m.gain_orientation(spec.gains.orientation);
  for (const TargetBearing& t : spec.targets) {
    msg::TargetBearing target;
    target.neighbour(t.neighbour);
    target.g_star(to_vector(t.g_star));
    m.targets().push_back(std::move(target));
  }
  return m;
}

SpecSample from_message(const msg::FormationSpec& m, int expected_agent) {
  const std::string where = "formation_spec sample for agent " + std::to_string(m.agent());
  if (expected_agent >= 0 && m.agent() != expected_agent) {
    reject(where + ": expected agent " + std::to_string(expected_agent));
  }
  if (m.agents() < 2 || m.agent() < 0 || m.agent() >= m.agents()) {
    reject(where + ": agent id outside [0, agents = " + std::to_string(m.agents()) + ")");
  }
  if (m.dimension() < 2 || m.dimension() > 64) {
    reject(where + ": dimension " + std::to_string(m.dimension()) + " is not in [2, 64]");
  }
  if (m.law() != msg::LAW_GLOBAL && m.law() != msg::LAW_FRAMELESS) {
    reject(where + ": unknown law " + std::to_string(static_cast<int>(m.law())));
  }
  if (m.law() == msg::LAW_FRAMELESS && m.dimension() > 3) {
    reject(where + ": the frameless law needs dimension 2 or 3, not " +
           std::to_string(m.dimension()));
  }
  if (!std::isfinite(m.gain_position()) || !std::isfinite(m.gain_orientation())) {
    reject(where + ": non-finite gain");
  }
  if (m.targets().empty()) reject(where + ": no neighbours");
  AgentSpec spec;
  spec.agent = m.agent();
  spec.dimension = m.dimension();
  spec.law = m.law() == msg::LAW_GLOBAL ? Law::kGlobal : Law::kFrameless;
  spec.gains.position = m.gain_position();
  spec.gains.orientation = m.gain_orientation();
  int previous = -1;
  for (const msg::TargetBearing& t : m.targets()) {
    const std::string field = where + ": target bearing towards " + std::to_string(t.neighbour());
    if (t.neighbour() <= previous || t.neighbour() >= m.agents() || t.neighbour() == m.agent()) {
      reject(field + ": neighbour ids must increase, lie in [0, agents) and differ from the agent");
    }
    previous = t.neighbour();
    expect_numbers(t.g_star(), static_cast<size_t>(m.dimension()), field);
    spec.targets.push_back({t.neighbour(), vector_of(t.g_star())});
  }
  SpecSample sample;
  sample.spec = std::move(spec);
  sample.agents = m.agents();
  sample.run = m.run();
  sample.mode = m.lockstep() ? Mode::kLockstep : Mode::kRealtime;
  sample.finished = m.finished();
  return sample;
}

msg::Sensing to_message(int agent, std::uint64_t run, long step, int stage, double t,
                        int dimension, const std::vector<NeighbourMeasurement>& measurements,
                        const Eigen::MatrixXd& compass) {
  msg::Sensing m;
  fill_message(m, agent, run, step, stage, t, dimension, measurements, compass);
  return m;
}

void fill_message(msg::Sensing& m, int agent, std::uint64_t run, long step, int stage, double t,
                  int dimension, const std::vector<NeighbourMeasurement>& measurements,
                  const Eigen::MatrixXd& compass) {
  m.agent(agent);
  m.run(run);
  m.step(step);
  m.stage(stage);
  m.t(t);
  m.dimension(dimension);
  m.neighbours().resize(measurements.size());
  for (size_t k = 0; k < measurements.size(); ++k) {
    const NeighbourMeasurement& nm = measurements[k];
    msg::NeighbourSensing& n = m.neighbours()[k];
    n.neighbour(nm.neighbour);
    assign(n.g_B(), nm.g_B);
    assign(n.R_B_Bj(), nm.R_B_Bj);
  }
  if (compass.size() > 0) {
    assign(m.compass_R_W_B(), compass);
  } else {
    m.compass_R_W_B().clear();
  }
}

SensingRound from_message(const msg::Sensing& m, const AgentSpec& spec, std::uint64_t run) {
  SensingRound round;
  from_message(m, spec, run, round);
  return round;
}

void from_message(const msg::Sensing& m, const AgentSpec& spec, std::uint64_t run,
                  SensingRound& round) {
  // Names of fields are built only for an error, and `round` keeps its storage: a valid
  // sample of the shape of the one before allocates nothing.
  const auto where = [&m] {
    return "sensing sample (agent " + std::to_string(m.agent()) + ", step " +
           std::to_string(m.step()) + ")";
  };
  if (m.agent() != spec.agent) reject(where() + ": expected agent " + std::to_string(spec.agent));
  if (run != 0 && m.run() != run) {
    reject(where() + ": belongs to run " + std::to_string(m.run()) + ", not " + std::to_string(run));
  }
  if (m.dimension() != spec.dimension) {
    reject(where() + ": dimension " + std::to_string(m.dimension()) + ", expected " +
           std::to_string(spec.dimension));
  }
  if (m.step() < 0 || m.stage() < 0 || m.stage() > 3 || !std::isfinite(m.t())) {
    reject(where() + ": bad step, stage or time");
  }
  const int d = spec.dimension;
  round.step = static_cast<long>(m.step());
  round.stage = m.stage();
  round.t = m.t();
  const auto& neighbours = m.neighbours();
  round.measurements.resize(neighbours.size());  // kept elements keep their vectors
  for (size_t k = 0; k < neighbours.size(); ++k) {
    const msg::NeighbourSensing& n = neighbours[k];
    const auto field = [&] { return where() + ": neighbour " + std::to_string(n.neighbour()); };
    bool known = false;
    for (const TargetBearing& target : spec.targets) known = known || target.neighbour == n.neighbour();
    if (!known) reject(field() + " is not a neighbour in the formation spec");
    // Each at most once (at most kMaxNeighbours of them: the quadratic scan allocates nothing).
    for (size_t earlier = 0; earlier < k; ++earlier) {
      if (neighbours[earlier].neighbour() == n.neighbour()) reject(field() + " appears twice");
    }
    expect_numbers_lazy(n.g_B(), static_cast<size_t>(d), [&] { return field() + " g_B"; });
    expect_numbers_lazy(n.R_B_Bj(), static_cast<size_t>(d * d),
                        [&] { return field() + " R_B_Bj"; });
    NeighbourMeasurement& nm = round.measurements[k];
    nm.neighbour = n.neighbour();
    // Assigned from a map: storage of the same size is reused.
    nm.g_B = Eigen::Map<const Eigen::VectorXd>(n.g_B().data(), d);
    if (nm.g_B.norm() == 0.0) reject(field() + " g_B is the zero vector");
    nm.R_B_Bj = Eigen::Map<const Eigen::MatrixXd>(n.R_B_Bj().data(), d, d);
  }
  if (spec.law == Law::kGlobal) {
    expect_numbers_lazy(m.compass_R_W_B(), static_cast<size_t>(d * d),
                        [&] { return where() + " compass_R_W_B"; });
    round.R_W_B = Eigen::Map<const Eigen::MatrixXd>(m.compass_R_W_B().data(), d, d);
  } else if (!m.compass_R_W_B().empty()) {
    reject(where() + ": carries a compass, but the frameless law must not see the world frame");
  } else {
    round.R_W_B.resize(0, 0);
  }
}

msg::Command to_message(int agent, std::uint64_t run, long step, int stage, const Twist& twist,
                        double compute_time_s) {
  msg::Command m;
  fill_message(m, agent, run, step, stage, twist, compute_time_s);
  return m;
}

void fill_message(msg::Command& m, int agent, std::uint64_t run, long step, int stage,
                  const Twist& twist, double compute_time_s) {
  m.agent(agent);
  m.run(run);
  m.step(step);
  m.stage(stage);
  assign(m.v_B(), twist.v);
  assign(m.w_B(), twist.w);
  m.compute_time_s(compute_time_s);
}

Twist twist_from_message(const msg::Command& m, int dimension) {
  Twist twist;
  twist_from_message(m, dimension, twist);
  return twist;
}

void twist_from_message(const msg::Command& m, int dimension, Twist& twist) {
  const auto where = [&m] {
    return "command sample (agent " + std::to_string(m.agent()) + ", step " +
           std::to_string(m.step()) + ")";
  };
  expect_numbers_lazy(m.v_B(), static_cast<size_t>(dimension), [&] { return where() + " v_B"; });
  const size_t w_size = m.w_B().size();
  if (w_size != 0 && w_size != static_cast<size_t>(rotation_coordinates(dimension))) {
    reject(where() + " w_B has " + std::to_string(w_size) + " numbers, expected 0 or " +
           std::to_string(rotation_coordinates(dimension)));
  }
  if (!all_finite(m.w_B())) reject(where() + " w_B holds a non-finite number");
  // Assigned from maps: storage of the same size is reused.
  twist.v = Eigen::Map<const Eigen::VectorXd>(m.v_B().data(), static_cast<Eigen::Index>(m.v_B().size()));
  twist.w = Eigen::Map<const Eigen::VectorXd>(m.w_B().data(), static_cast<Eigen::Index>(w_size));
}

msg::Telemetry to_telemetry(const WorldState& state, std::uint64_t run, long step, long steps,
                            double t, double bearing_error, double sync_error) {
  msg::Telemetry m;
  m.run(run);
  m.step(step);
  m.steps(steps);
  m.t(t);
  m.bearing_error(bearing_error);
  m.sync_error(sync_error);
  const int d = state.dimension();
  for (int i = 0; i < state.agents(); ++i) {
    msg::Pose pose;
    pose.agent(i);
    std::array<double, 3> p{0.0, 0.0, 0.0};
    for (int r = 0; r < std::min(d, 3); ++r) p[r] = state.positions(r, i);
    pose.p_W(p);
    if (d == 2 || d == 3) {
      const Eigen::Vector4d q = quaternion_from_rotation(lift_to_3d(state.orientations[i]));
      pose.q_W_B({q(0), q(1), q(2), q(3)});
    } else {
      pose.q_W_B({1.0, 0.0, 0.0, 0.0});
    }
    m.poses().push_back(pose);
  }
  return m;
}

}  // namespace sextant::dds
