#pragma once
// The picture channels of a row, /agents (foxglove.PosesInFrame) and /formation
// (foxglove.SceneUpdate), as JSON text (docs/recording.md). Each agent's pose is formatted once
// per row (PoseTexts) and copied into every message that shows it; the target ghost's points are
// formatted again only when the formation's scale changes in its first three digits.

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "sextant/record/channels.h"

namespace sextant::record {

/// Each agent's pose of a row as JSON text, formatted once for every message that shows it:
/// {"position":{"x":..,"y":..,"z":..},"orientation":{"x":..,"y":..,"z":..,"w":..}}.
struct PoseTexts {
  std::string text;
  std::vector<std::size_t> pose_begin, position_end, pose_end;  // the position starts at
                                                                // pose_begin + 12
  std::string_view pose(int i) const {
    return std::string_view(text).substr(pose_begin[i], pose_end[i] - pose_begin[i]);
  }
  std::string_view position(int i) const {
    const std::size_t begin = pose_begin[i] + 12;  // past {"position":
    return std::string_view(text).substr(begin, position_end[i] - begin);
  }
};

void make_pose_texts(const Row& row, PoseTexts& poses);

/// The ghost's points of the last row (its scale to three digits): the same text while the
/// scale stays within them.
struct GhostPoints {
  double scale = std::numeric_limits<double>::quiet_NaN();
  double p10 = 0.0;
  std::string text;
};

/// /formation's message of `row` into `out`; `ghost` keeps the target's points between rows.
void formation_message(const RunInfo& run, const Row& row, const PoseTexts& poses,
                       std::string& out, GhostPoints& ghost);

/// /agents' message of `row` into `out`.
void agents_message(const Row& row, const PoseTexts& poses, std::string& out);

}  // namespace sextant::record
