#pragma once
// The newest command the world has from each agent: what a lockstep round waits for and what
// a realtime world holds (zero-order hold) until a newer one arrives.

#include <chrono>
#include <vector>

#include "sextant/model/control.h"

namespace sextant::world {

using Clock = std::chrono::steady_clock;

struct HeldCommand {
  bool present = false;
  long step = -1;  // the round it answers
  int stage = 0;
  Twist twist;
  Clock::time_point received;
};

class LatestCommands {
 public:
  explicit LatestCommands(int agents) : held_(static_cast<size_t>(agents)) {}

  /// Keeps `twist` as agent i's newest command if it answers a later round than the one held;
  /// false (and nothing kept) for an older or a repeated answer. The twists are swapped: `twist`
  /// is left with the storage of the command it replaced, which the transport decodes the next
  /// command into (no allocation per command).
  bool offer(int agent, long step, int stage, Twist&& twist, Clock::time_point received);
  /// Whether agent i answered round (step, stage): the one test of "answered" in the world.
  bool answered(int agent, long step, int stage) const {
    const HeldCommand& h = held_[agent];
    return h.present && h.step == step && h.stage == stage;
  }
  const HeldCommand& of(int agent) const { return held_[agent]; }
  int agents() const { return static_cast<int>(held_.size()); }

 private:
  std::vector<HeldCommand> held_;
};

}  // namespace sextant::world
