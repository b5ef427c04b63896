#include "sextant/world/latest_commands.h"

#include <utility>

namespace sextant::world {

bool LatestCommands::offer(int agent, long step, int stage, Twist&& twist,
                           Clock::time_point received) {
  HeldCommand& h = held_[agent];
  if (h.present && (step < h.step || (step == h.step && stage <= h.stage))) return false;
  h.present = true;
  h.step = step;
  h.stage = stage;
  h.twist.v.swap(twist.v);
  h.twist.w.swap(twist.w);
  h.received = received;
  return true;
}

}  // namespace sextant::world
