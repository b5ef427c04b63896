#pragma once
// Formation and scenario files (docs/scenarios.md), parsed with yaml-cpp and validated
// completely. Every violation throws InputError naming the file, the field and the value.

#include <string>

#include "sextant/model/scenario.h"

namespace sextant {

/// Reads a formation file (contract: dimension, positions | bearings, edges).
Formation load_formation(const std::string& path);
/// Parses formation text; `file` names it in messages.
Formation parse_formation_text(const std::string& text, const std::string& file);

/// Reads a scenario file; a formation given as a path is resolved relative to it.
Scenario load_scenario(const std::string& path);
/// Parses scenario text (for tests); `file` names it in messages and anchors relative paths.
Scenario parse_scenario_text(const std::string& text, const std::string& file);

}  // namespace sextant
