#pragma once
// Core types <-> topic samples. Every sample read from the wire is validated here: a bad
// sample (wrong sizes, NaN, unknown agent, another run) throws InputError naming the topic,
// the field and the value, so that the node logs it, counts it and carries on. Doubles are
// copied unchanged (matrices column-major): lockstep runs equal `sim` bit for bit.

#include <cstdint>
#include <vector>

#include <sextant/msg/command.h>
#include <sextant/msg/formation_spec.h>
#include <sextant/msg/sensing.h>
#include <sextant/msg/telemetry.h>

#include "sextant/model/dynamics.h"
#include "sextant/model/world.h"

namespace sextant::dds {

/// Throws InputError naming the scenario unless every sample of its run fits the bounded
/// topic types (idl/sensing.idl): dimension <= msg::kMaxDimension, every agent with at most
/// msg::kMaxNeighbours neighbours.
void require_fits_topics(const Scenario& scenario);

msg::FormationSpec to_message(const AgentSpec& spec, int agents, std::uint64_t run, Mode mode);

/// A FormationSpec sample as the agent uses it.
struct SpecSample {
  AgentSpec spec;
  int agents = 0;
  std::uint64_t run = 0;
  Mode mode = Mode::kLockstep;
  bool finished = false;  // the world's run is over (the world's last word before it leaves)
};
/// Throws InputError unless the sample is a consistent spec for `expected_agent` (-1: any).
SpecSample from_message(const msg::FormationSpec& message, int expected_agent);

/// `compass` is sent only when non-empty (global law).
msg::Sensing to_message(int agent, std::uint64_t run, long step, int stage, double t,
                        int dimension, const std::vector<NeighbourMeasurement>& measurements,
                        const Eigen::MatrixXd& compass);
/// The same sample written into `out`, reusing the capacity of its sequences (no allocation
/// once `out` has held a sample of this shape): the world's per-round path.
void fill_message(msg::Sensing& out, int agent, std::uint64_t run, long step, int stage, double t,
                  int dimension, const std::vector<NeighbourMeasurement>& measurements,
                  const Eigen::MatrixXd& compass);
/// Validates against the agent's spec: agent id, run, dimension, sizes, finite values, every
/// neighbour one of the spec's (each once), a compass exactly when the law needs one.
SensingRound from_message(const msg::Sensing& message, const AgentSpec& spec, std::uint64_t run);
/// The same, into `round`, reusing its storage (the agent's per-sample path): no allocation once
/// `round` has held a sample of this shape. On InputError `round` holds a partial decode.
void from_message(const msg::Sensing& message, const AgentSpec& spec, std::uint64_t run,
                  SensingRound& round);

msg::Command to_message(int agent, std::uint64_t run, long step, int stage, const Twist& twist,
                        double compute_time_s);
/// The same, into `out`, reusing its sequences' capacity (the agent's per-round path).
void fill_message(msg::Command& out, int agent, std::uint64_t run, long step, int stage,
                  const Twist& twist, double compute_time_s);
/// Validates sizes (v: d; w: 0 or the rotation generator size) and finiteness.
Twist twist_from_message(const msg::Command& message, int dimension);
/// The same, into `twist`, reusing its storage (the world's per-command path): no allocation
/// once `twist` has held a command of this shape. On InputError `twist` is unchanged.
void twist_from_message(const msg::Command& message, int dimension, Twist& twist);

/// True poses of every agent for observers.
msg::Telemetry to_telemetry(const WorldState& state, std::uint64_t run, long step, long steps,
                            double t, double bearing_error, double sync_error);

}  // namespace sextant::dds
