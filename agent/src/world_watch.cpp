#include "world_watch.h"

namespace sextant::agent {

void WorldWatch::matched(int current, Clock::time_point now) {
  if (current > 0) {
    // The world again (or for the first time): a cut-off is over (a goodbye is final).
    seen_ = true;
    unmatched_ = dropped_ = false;
    return;
  }
  if (seen_ && !unmatched_) {
    unmatched_ = true;
    unmatched_at_ = now;
  }
}

void WorldWatch::participant_dropped(Clock::time_point now) {
  if (dropped_) return;
  dropped_ = true;
  dropped_at_ = now;
}

void WorldWatch::world_silent(Clock::time_point now) {
  if (silent_) return;
  silent_ = true;
  silent_at_ = now;
}

WorldWatch::Verdict WorldWatch::verdict(Clock::time_point now) const {
  if (goodbye_) return Verdict::kLeft;
  if (!seen_) return Verdict::kServe;  // still starting
  if (silent_) return now - silent_at_ > lost_timeout_ ? Verdict::kLostForGood : Verdict::kServe;
  if (!unmatched_) return Verdict::kServe;
  if (dropped_) return now - dropped_at_ > lost_timeout_ ? Verdict::kLostForGood : Verdict::kServe;
  return now - unmatched_at_ >= kGoodbyeGrace ? Verdict::kLeft : Verdict::kServe;
}

}  // namespace sextant::agent
