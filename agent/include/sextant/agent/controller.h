#pragma once
// An agent's control law, the one part of an agent program a user writes (docs/extending.md).
// The agent library does the rest: the agent's DDS participant, its spec, the validation of
// every sample, the answer to every round, its status and liveliness.
//
// A controller sees only what agent i senses, in its own body frame B_i: per neighbour j the
// bearing g_ij^b and the relative attitude Q_i^T Q_j (and, under the global law (8) only, its
// compass attitude R_W_B). It answers with a body-frame twist: v of size d, and w of size 3
// in 3-D or 1 in 2-D (empty: no attitude control).

#include <functional>
#include <memory>

#include "sextant/model/world.h"

namespace sextant::agent {

class Controller {
 public:
  virtual ~Controller() = default;
  /// The body twist agent i holds over the round's step. Called on the middleware's receive
  /// thread, one round at a time; must not block. An exception is a failure of the agent
  /// program (it exits 1).
  virtual Twist command(const SensingRound& round) = 0;
  /// command() written into `twist`, which holds this controller's answer to the round before
  /// (its storage may be reused): what the agent library calls. The default calls command();
  /// the paper's laws override it so that answering a round allocates nothing.
  virtual void command_into(const SensingRound& round, Twist& twist) { twist = command(round); }
};

/// Makes agent i's controller once its spec is known (the spec of a new run makes a new one).
/// The spec says the agent's law, gains and the target bearing g*_ij to each neighbour.
using ControllerFactory = std::function<std::unique_ptr<Controller>(const AgentSpec& spec)>;

/// Offered every valid sensing round before the controller; false: the round is ignored, as if
/// lost in transport (agent_main.h ProgramOptions::sensing_filter).
using SensingFilter = std::function<bool(const SensingRound& round)>;

/// Zhao & Zelazo's laws as Sextant ships them: (19) for the frameless law, (8) with a compass
/// for the global one (AgentController, the same function `sim` calls).
std::unique_ptr<Controller> paper_controller(const AgentSpec& spec);

}  // namespace sextant::agent
