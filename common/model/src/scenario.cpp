#include "sextant/model/scenario.h"

#include <cmath>

#include "sextant/base/error.h"

namespace sextant {

const char* mode_name(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }
Mode parse_mode(const std::string& name, const std::string& field) {
  std::string names;
  for (Mode mode : kModes) {
    if (name == mode_name(mode)) return mode;
    names += (names.empty() ? "" : " or ") + std::string(mode_name(mode));
  }
  throw InputError(field + ": unknown mode '" + name + "' (" + names + ")");
}

const char* integrator_name(Integrator i) { return i == Integrator::kHold ? "hold" : "rk4"; }
const char* fault_kind_name(FaultKind kind) {
  switch (kind) {
    case FaultKind::kKill: return "kill";
    case FaultKind::kDrop: return "drop";
    case FaultKind::kDelay: return "delay";
    case FaultKind::kFreeze: return "freeze";
  }
  return "?";
}
const char* fault_topic_name(FaultTopic topic) {
  return topic == FaultTopic::kSensing ? "sensing" : "command";
}
FaultKind fault_kind(const Fault& fault) {
  return std::visit([](const auto& f) { return f.kKind; }, fault);
}

long Scenario::steps() const { return std::lround(duration / dt); }

double Scenario::realtime_rate_hz() const { return runtime.rate_hz > 0.0 ? runtime.rate_hz : 1.0 / dt; }

}  // namespace sextant
