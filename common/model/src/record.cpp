#include "sextant/model/record.h"

#include <charconv>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>

#include "sextant/base/error.h"
#include "sextant/geometry/geometry.h"
#include "sextant/geometry/point_pairs.h"
#include "sextant/model/assumptions.h"
#include "sextant/model/world.h"
#include "sextant/record/mcap_writer.h"
#include "sextant/record/recording_thread.h"

namespace sextant {

FormationErrors formation_errors(const Scenario& scenario, const WorldState& state) {
  const Graph& graph = scenario.formation.graph;
  FormationErrors errors;
  for (int k = 0; k < graph.edge_count(); ++k) {
    const Edge& e = graph.edge(k);
    const Eigen::VectorXd e_W = state.positions.col(e.head) - state.positions.col(e.tail);
    const Eigen::VectorXd g_W = e_W / e_W.norm();
    const Eigen::VectorXd& g_star = scenario.formation.bearings.col(k);
    // The law's frame: B_i for the frameless law (19), the common frame for law (8).
    for (const int end : {e.tail, e.head}) {
      const double sign = end == e.tail ? 1.0 : -1.0;
      const Eigen::VectorXd g = scenario.law == Law::kFrameless
                                    ? Eigen::VectorXd(state.orientations[end].transpose() * g_W)
                                    : g_W;
      errors.bearing = std::max(errors.bearing, (sign * g - sign * g_star).norm());
    }
  }
  // max over all pairs of |Q_i^T Q_j - I|_F, without visiting every pair at large n.
  errors.sync = farthest_attitude_pair(state.orientations);
  return errors;
}

double min_pairwise_distance(const Eigen::Ref<const Eigen::MatrixXd>& positions) {
  return closest_pair_distance(positions);  // a grid: linear time, the all-pairs loop's double
}

Eigen::MatrixXd mean_orientation(const std::vector<Eigen::MatrixXd>& orientations) {
  SEXTANT_DEMAND(!orientations.empty());
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(orientations[0].rows(), orientations[0].cols());
  for (const Eigen::MatrixXd& R : orientations) sum += R;
  return nearest_rotation(sum);  // chordal L2 mean
}

CollisionCondition collision_condition(const Scenario& scenario, const WorldState& initial,
                                       double gamma, bool commands_delayed) {
  CollisionCondition c;
  c.gamma = gamma;
  if (scenario.law != Law::kGlobal) {
    c.applies = false;
    c.reason =
        "Zhao & Zelazo prove Thm 12 for law (8)/(9) only: its proof needs |delta(t)| <= "
        "|delta(0)| (V-dot <= 0, (12)), which law (19) does not give: while the attitudes "
        "synchronise, the input h(t) of (21) can move the agents away from the target of Def. 8";
    return c;
  }
  // The premise |delta(t)| <= |delta(0)| comes from V-dot <= 0 of (12) for law (8) applied
  // exactly, at once, by every agent: whatever makes the applied velocity differ from (8)
  // voids it.
  std::vector<std::string> voids;
  if (scenario.noise.active()) {
    voids.push_back(
        "the bearings (or attitudes) are sensed with noise, so the applied velocity "
        "is not (8) of the true bearings");
  }
  bool kill = false, freeze = false, drop = false, delay = false;
  for (const Fault& fault : scenario.faults) {
    switch (fault_kind(fault)) {
      case FaultKind::kKill:
        kill = true;
        break;
      case FaultKind::kFreeze:
        freeze = true;
        break;
      case FaultKind::kDrop:
        drop = true;
        break;
      case FaultKind::kDelay:
        delay = true;
        break;
    }
  }
  if (kill || freeze)
    voids.push_back("agents are killed or frozen (faults), so they do not follow (8)");
  if (drop) voids.push_back("samples are dropped (faults), so commands act on stale bearings");
  if (delay || commands_delayed) {
    voids.push_back(
        "commands act late (a delay fault, or the transport's latency in realtime "
        "mode), so the velocity is (8) of earlier bearings");
  }
  if (!voids.empty()) {
    c.applies = false;
    c.reason =
        "Thm 12's proof needs |delta(t)| <= |delta(0)| (V-dot <= 0, (12)) of law (8) "
        "applied exactly, which this run does not give: ";
    for (size_t k = 0; k < voids.size(); ++k) c.reason += (k ? "; " : "") + voids[k];
    return c;
  }
  const Graph& graph = scenario.formation.graph;
  const int n = graph.agents();
  // Law (8): the target formation of Def. 7, bearings g*_k in the common frame.
  const TargetFormation target = target_formation(
      graph, scenario.formation.bearings, centroid(initial.positions), scale(initial.positions));
  c.delta0 = (initial.positions - target.positions).norm();
  c.bound = (min_pairwise_distance(target.positions) - gamma) / std::sqrt(double(n));  // (17)
  c.satisfied = c.delta0 < c.bound;
  return c;
}

record::RunInfo run_info(const Scenario& scenario, const std::string& mode, bool dds) {
  record::RunInfo run;
  run.scenario = scenario.name;
  run.mode = mode;
  run.law = law_name(scenario.law);
  run.dimension = scenario.dimension();
  run.agents = scenario.agents();
  run.dt = scenario.dt;
  run.steps = scenario.steps();
  run.record_every = scenario.record_every;
  const Graph& graph = scenario.formation.graph;
  for (int k = 0; k < graph.edge_count(); ++k) run.edges.push_back({graph.edge(k).tail, graph.edge(k).head});
  // p* at centroid 0 and scale 1 (Zhao & Zelazo Sec. III-A), its first three coordinates.
  const Configuration& p_star = scenario.formation.positions;
  run.target = Eigen::Matrix3Xd::Zero(3, p_star.cols());
  if (p_star.cols() > 0) {
    const Eigen::VectorXd c = centroid(p_star);
    const double s = scale(p_star);
    const int rows = std::min<int>(3, static_cast<int>(p_star.rows()));
    for (int i = 0; i < p_star.cols(); ++i) {
      for (int r = 0; r < rows; ++r) run.target(r, i) = (p_star(r, i) - c(r)) / (s > 0.0 ? s : 1.0);
    }
  }
  run.dds = dds;
  return run;
}

RunRecorder::RunRecorder(const Scenario& scenario, const std::string& out_dir,
                         const std::string& mode, RecorderOptions options)
    : scenario_(scenario), out_dir_(out_dir), mode_(mode), options_(options),
      min_distance_(std::numeric_limits<double>::infinity()) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir_, ec);
  if (ec) throw InputError(out_dir_ + ": --out: cannot create directory: " + ec.message());
  trajectory_.open(out_dir_ + "/trajectory.csv");
  events_.open(out_dir_ + "/events.jsonl");
  errors_.open(out_dir_ + "/errors.csv");
  if (!trajectory_ || !events_ || !errors_) throw InputError(out_dir_ + ": --out: cannot write files there");
  trajectory_ << "t,agent,px,py,pz,qw,qx,qy,qz\n";
  trajectory_ << std::setprecision(17);
  errors_ << "t,bearing_error,sync_error\n" << std::setprecision(17);
  if (options_.mcap) {
    mcap_ = std::make_unique<record::McapWriter>(out_dir_ + "/run.mcap");
    recording_ = std::make_unique<record::RecordingThread>(
        *mcap_, run_info(scenario, mode, options_.dds));
  } else {
    std::filesystem::remove(out_dir_ + "/run.mcap", ec);  // not a file of an earlier run
  }
}

RunRecorder::~RunRecorder() { close_mcap(); }

void RunRecorder::close_mcap() {
  if (!recording_) return;
  std::string error = recording_->finish();
  if (error.empty()) {
    try {
      mcap_->close();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (!error.empty()) std::cerr << "sextant: run.mcap not complete: " << error << std::endl;
  recording_.reset();
  mcap_.reset();
}

std::uint64_t RunRecorder::publish_time() const {
  return options_.wall_clock ? record::wall_clock_ns() : 0;
}

bool RunRecorder::records_samples(long step) const {
  return recording_ && options_.dds && step % scenario_.record_every == 0;
}

void RunRecorder::sensing_sample(double t, std::string cdr) {
  if (recording_ && options_.dds) recording_->sensing(t, std::move(cdr), publish_time());
}

void RunRecorder::command_sample(double t, std::string cdr) {
  if (recording_ && options_.dds) recording_->command(t, std::move(cdr), publish_time());
}

namespace {

/// Appends x as printf("%.17g") would write it (what `ostream << setprecision(17)` writes),
/// through std::to_chars: several times faster than the stream on the lockstep world's
/// critical path, and the same bytes.
void append(std::string& out, double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x,
                                    std::chars_format::general, 17);
  out.append(buffer, result.ptr);
}

void append(std::string& out, int x) {
  char buffer[16];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  out.append(buffer, result.ptr);
}

}  // namespace

void RunRecorder::write_rows(long step, double t, const WorldState& state,
                             double min_distance) {
  const int d = state.dimension();
  const int n = state.agents();
  record::Row row;
  row.step = step;
  row.t = t;
  row.p_W.resize(3, n);
  row.q_W_B.resize(4, n);
  row_.clear();
  for (int i = 0; i < n; ++i) {
    // Dimensions above 3 (law (8) only, attitudes constant) keep the first three coordinates.
    const Eigen::Vector4d q = d <= 3 ? quaternion_from_rotation(lift_to_3d(state.orientations[i]))
                                     : Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
    row.p_W.col(i) << state.positions(0, i), state.positions(1, i),
        d >= 3 ? state.positions(2, i) : 0.0;
    row.q_W_B.col(i) = q;
    append(row_, t);
    row_ += ',';
    append(row_, i);
    for (int k = 0; k < 3; ++k) {
      row_ += ',';
      append(row_, row.p_W(k, i));
    }
    for (int k = 0; k < 4; ++k) {
      row_ += ',';
      append(row_, row.q_W_B(k, i));
    }
    row_ += '\n';
  }
  trajectory_.write(row_.data(), static_cast<std::streamsize>(row_.size()));
  const FormationErrors e = formation_errors(scenario_, state);
  row_.clear();
  append(row_, t);
  row_ += ',';
  append(row_, e.bearing);
  row_ += ',';
  append(row_, e.sync);
  row_ += '\n';
  errors_.write(row_.data(), static_cast<std::streamsize>(row_.size()));
  if (!recording_) return;
  // The metrics of /errors, as summary.json computes them at the end.
  const Eigen::VectorXd c = centroid(state.positions);
  row.bearing_error = e.bearing;
  row.sync_error = e.sync;
  row.centroid_drift = (c - initial_centroid_).norm();
  row.scale = scale(state.positions);
  row.scale_drift = std::abs(row.scale - initial_scale_);
  row.min_distance = min_distance;
  for (int k = 0; k < std::min(3, d); ++k) row.centroid_W(k) = c(k);
  recording_->row(std::move(row), publish_time());
}

void RunRecorder::observe(long step, double t, const WorldState& state, bool last) {
  observe(step, t, state, last, min_pairwise_distance(state.positions));
}

void RunRecorder::observe(long step, double t, const WorldState& state, bool last,
                          double min_distance) {
  if (step == 0) {
    initial_ = state;
    initial_centroid_ = centroid(state.positions);
    initial_scale_ = scale(state.positions);
  }
  min_distance_ = std::min(min_distance_, min_distance);
  if (step == last_recorded_step_) return;
  if (step == 0 || last || step % scenario_.record_every == 0) {
    write_rows(step, t, state, min_distance);
    last_recorded_step_ = step;
    last_recorded_t_ = t;
  }
}

void RunRecorder::event(nlohmann::json line, double t) {
  if (!line.contains("t")) line["t"] = t;
  events_ << line.dump() << '\n';
  events_.flush();
  if (recording_) recording_->event(std::move(line), t, publish_time());
}

nlohmann::json RunRecorder::finish(const WorldState& final_state, long steps,
                                   nlohmann::json extra) {
  const FormationErrors errors = formation_errors(scenario_, final_state);
  const CollisionCondition thm12 =
      collision_condition(scenario_, initial_, 0.0, mode_ == "realtime");
  nlohmann::json collision = {{"theorem", "Zhao & Zelazo Thm 12"}, {"applies", thm12.applies}};
  if (thm12.applies) {
    collision["delta0"] = thm12.delta0;
    collision["bound"] = thm12.bound;
    collision["gamma"] = thm12.gamma;
    collision["satisfied"] = thm12.satisfied;
    collision["target_orientation"] = "global frame";
  } else {
    collision["reason"] = thm12.reason;
  }
  const double scale0 = scale(initial_.positions);
  nlohmann::json summary = {
      {"scenario", scenario_.name},
      {"scenario_path", std::filesystem::absolute(scenario_.path).string()},
      {"mode", mode_},
      {"law", law_name(scenario_.law)},
      {"agents", scenario_.agents()},
      {"edges", scenario_.formation.graph.edge_count()},
      {"dimension", scenario_.dimension()},
      {"dt", scenario_.dt},
      {"steps", steps},
      {"duration", static_cast<double>(steps) * scenario_.dt},
      {"converged", errors.bearing < scenario_.convergence_tolerance &&
                        (scenario_.law == Law::kGlobal ||
                         errors.sync < scenario_.convergence_tolerance)},
      {"convergence_tolerance", scenario_.convergence_tolerance},
      {"final_bearing_error", errors.bearing},
      {"final_sync_error", errors.sync},
      {"centroid_drift", (centroid(final_state.positions) - centroid(initial_.positions)).norm()},
      {"scale_drift", std::abs(scale(final_state.positions) - scale0)},
      {"relative_scale_drift", std::abs(scale(final_state.positions) - scale0) / scale0},
      {"min_distance", min_distance_},
      {"collision_condition", collision},
      {"assumption_2", assumption_2_json(check_assumption_2(scenario_))},
  };
  for (auto& [key, value] : extra.items()) summary[key] = value;
  std::ofstream out(out_dir_ + "/summary.json");
  out << std::setw(2) << summary << '\n';
  trajectory_.close();
  events_.close();
  errors_.close();
  if (recording_) {
    recording_->metadata("sextant.summary", {{"json", summary.dump()}});
    close_mcap();
  }
  return summary;
}

}  // namespace sextant
