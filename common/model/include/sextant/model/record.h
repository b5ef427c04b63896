#pragma once
// Run outputs (docs/scenarios.md, "Outputs"): trajectory.csv, summary.json, events.jsonl, plus
// errors.csv (t, bearing_error, sync_error at each recorded step), and run.mcap: the same
// rows and events on the channels of sextant/record/channels.h (docs/recording.md). The
// picture is drawn from these files by the coordinator (deploy/plots/plot_run.py).

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "sextant/record/channels.h"

#include "sextant/model/dynamics.h"
#include "sextant/model/scenario.h"

namespace sextant {

/// Errors of a formation state against a scenario's target bearings.
struct FormationErrors {
  double bearing = 0.0;  // max over edges and both ends of |g_ij in the law's frame - g*_ij|
  double sync = 0.0;     // max over all pairs of |Q_i^T Q_j - I|_F
};
FormationErrors formation_errors(const Scenario& scenario, const WorldState& state);

/// The smallest distance between any two agents.
double min_pairwise_distance(const Eigen::Ref<const Eigen::MatrixXd>& positions);

/// Sufficient collision-avoidance condition of Zhao & Zelazo Thm 12 at the start:
/// |delta(0)| < (min_ij |p*_i - p*_j| - gamma) / sqrt(n), with p* the target formation of
/// Def. 7. Thm 12 is proved for law (8)/(9) only: its proof needs |delta(t)| <= |delta(0)|,
/// which holds there because V = |delta|^2 / 2 does not grow ((12)). Under law (19) the
/// position error is driven by the input h(t) of (21) while the attitudes synchronise, and
/// |delta| can grow, so for law (19) the condition does not apply (`applies` false, `reason`
/// says why, nothing else is computed). The same premise fails for law (8) when the velocity
/// applied is not (8) of the true bearings at once: sensing noise, faults (kill, freeze, drop,
/// delay) and `commands_delayed` (a realtime run, where commands act after the transport's
/// latency); then too `applies` is false with the reasons.
struct CollisionCondition {
  bool applies = true;
  std::string reason;  // why it does not apply
  double delta0 = 0.0;
  double bound = 0.0;
  double gamma = 0.0;
  bool satisfied = false;
};
CollisionCondition collision_condition(const Scenario& scenario, const WorldState& initial,
                                       double gamma = 0.0, bool commands_delayed = false);

/// Chordal mean of the attitudes (the synchronised Q* at the end of a run).
Eigen::MatrixXd mean_orientation(const std::vector<Eigen::MatrixXd>& orientations);

namespace record {
class McapWriter;
class RecordingThread;
}  // namespace record

/// What a RunRecorder records besides the CSV and JSON files.
struct RecorderOptions {
  bool mcap = true;         // DIR/run.mcap (`--no-mcap` turns it off)
  bool dds = false;         // with /dds/sensing and /dds/command (the world of `sextant run`)
  bool wall_clock = false;  // publish times from the wall clock (`run`); else the log times
};

/// The channels' description of a run of `scenario` in `mode` (sim, lockstep, realtime).
record::RunInfo run_info(const Scenario& scenario, const std::string& mode, bool dds);

/// Streams a run into DIR; keeps only what the summary needs in memory. run.mcap is encoded,
/// compressed and written on a thread of its own (record::RecordingThread): a row costs the
/// caller a copy of its doubles.
class RunRecorder {
 public:
  /// Creates DIR (and parents); throws InputError if it cannot be written.
  RunRecorder(const Scenario& scenario, const std::string& out_dir, const std::string& mode,
              RecorderOptions options = {});
  ~RunRecorder();  // completes run.mcap when finish() was not reached (an exception)
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// Records the state at `step` if it is due (every record_every steps, step 0, last step).
  void observe(long step, double t, const WorldState& state, bool last = false);
  /// observe() given min_pairwise_distance(state.positions) computed already (the step
  /// loop's health check computes it: StepLoop::min_distance()).
  void observe(long step, double t, const WorldState& state, bool last, double min_distance);
  /// Appends one event line; "t" is added when missing.
  void event(nlohmann::json line, double t);
  /// Writes summary.json (metrics plus `extra` merged in) and closes the files.
  nlohmann::json finish(const WorldState& final_state, long steps, nlohmann::json extra = {});

  /// Whether the DDS samples of the rounds of `step` go into run.mcap: with RecorderOptions
  /// dds, for the steps whose rows are recorded (every record_every-th).
  bool records_samples(long step) const;
  /// One serialised sample (CDR with its encapsulation header) of scenario time t: a sensing
  /// sample the world wrote, a command it accepted. Safe from any thread.
  void sensing_sample(double t, std::string cdr);
  void command_sample(double t, std::string cdr);

  const std::string& out_dir() const { return out_dir_; }

 private:
  void write_rows(long step, double t, const WorldState& state, double min_distance);
  std::uint64_t publish_time() const;
  void close_mcap();

  const Scenario& scenario_;
  std::string out_dir_;
  std::string mode_;
  std::ofstream trajectory_;
  std::ofstream events_;
  std::ofstream errors_;
  std::string row_;  // rows being formatted (write_rows), reused
  RecorderOptions options_;
  std::unique_ptr<record::McapWriter> mcap_;
  std::unique_ptr<record::RecordingThread> recording_;  // after mcap_: destroyed first
  WorldState initial_;
  Eigen::VectorXd initial_centroid_;
  double initial_scale_ = 0.0;
  double min_distance_;
  double last_recorded_t_ = -1.0;
  long last_recorded_step_ = -1;
};

}  // namespace sextant
