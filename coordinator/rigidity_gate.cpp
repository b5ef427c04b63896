#include "rigidity_gate.h"

#include <sstream>

#include "sextant/core/error.h"
#include "sextant/core/rigidity.h"

namespace sextant::cli {

void require_rigid_target(const Formation& formation, bool allow_flexible) {
  if (allow_flexible) return;
  const RigidityReport report = analyze_rigidity(formation.graph, formation.positions);
  if (report.infinitesimally_rigid) return;
  std::ostringstream out;
  out << formation.source << ": formation: the target formation is not infinitesimally bearing "
      << "rigid: rank R = " << report.rank << " < dn - d - 1 = " << report.required_rank
      << " (Zhao & Zelazo Thm 4); run `sextant analyze` on it, or pass --allow-flexible";
  throw InputError(out.str());
}

}  // namespace sextant::cli
