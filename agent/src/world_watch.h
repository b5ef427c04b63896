#pragma once
// Whether an agent still has a world to serve (docs/reliability.md). Its world left when it
// said goodbye (its spec again, marked finished, at the end of the run; or its participant
// left: REMOVED), or when its sensing writer went while the participant stayed. When instead the
// world fell silent (its spec writer's liveliness lapsed: participants have no lease, so that
// is how a cut-off or dead world shows; or, under a profile with a participant lease, its
// participant was dropped by it), the world may be cut off by the network (a partition) rather
// than gone: the agent keeps serving and takes the world back when it is heard (or its writer
// matches) again, for at most `lost_timeout_s`. No DDS here: AgentNode hands in what its
// listeners hear.

#include <chrono>

namespace sextant::agent {

class WorldWatch {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Verdict { kServe, kLeft, kLostForGood };

  /// A writer gone without a word from its participant counts as left after this long (the
  /// participant's own goodbye may be lost on a lossy link; a lease drop follows a writer's
  /// removal at once, on the same thread).
  static constexpr std::chrono::milliseconds kGoodbyeGrace{500};

  explicit WorldWatch(double lost_timeout_s) : lost_timeout_(lost_timeout_s) {}

  /// A new run: nothing seen yet.
  void reset() { *this = WorldWatch(lost_timeout_.count()); }
  /// The world's sensing writers now matched to the agent's reader.
  void matched(int current, Clock::time_point now);
  /// The world's participant was dropped (its lease expired: cut off, or dead).
  void participant_dropped(Clock::time_point now);
  /// The world's liveliness lapsed (cut off, or dead) or came back.
  void world_silent(Clock::time_point now);
  void world_heard() { silent_ = false; }
  /// The world said goodbye: its spec marked finished (the run is over), or its participant left.
  void said_goodbye() { goodbye_ = true; }

  Verdict verdict(Clock::time_point now) const;
  /// Cut off from the world, waiting for it to come back.
  bool cut_off() const { return (silent_ || (unmatched_ && dropped_)) && !goodbye_; }

 private:
  std::chrono::duration<double> lost_timeout_;
  bool seen_ = false;       // the world's writer matched once
  bool unmatched_ = false;  // and is not matched now
  bool dropped_ = false;    // its participant dropped by lease since it was last matched
  bool goodbye_ = false;    // it said goodbye
  bool silent_ = false;     // its liveliness lapsed and has not come back
  Clock::time_point unmatched_at_{};
  Clock::time_point dropped_at_{};
  Clock::time_point silent_at_{};
};

}  // namespace sextant::agent
