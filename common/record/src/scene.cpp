#include "scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "json_text.h"
#include "sextant/geometry/geometry.h"

using namespace std::string_view_literals;

namespace sextant::record {

namespace {

constexpr std::string_view kIdentityOrientation = "{\"x\":0,\"y\":0,\"z\":0,\"w\":1}";

void point(std::string& out, double x, double y, double z) {
  out += "{\"x\":"sv;
  json::number(out, x);
  out += ",\"y\":"sv;
  json::number(out, y);
  out += ",\"z\":"sv;
  json::number(out, z);
  out += '}';
}

}  // namespace

void make_pose_texts(const Row& row, PoseTexts& poses) {
  const int n = static_cast<int>(row.p_W.cols());
  poses.text.clear();
  poses.pose_begin.resize(n);
  poses.position_end.resize(n);
  poses.pose_end.resize(n);
  for (int i = 0; i < n; ++i) {
    poses.pose_begin[i] = poses.text.size();
    poses.text += "{\"position\":"sv;
    point(poses.text, row.p_W(0, i), row.p_W(1, i), row.p_W(2, i));
    poses.position_end[i] = poses.text.size();
    // Foxglove's quaternion is (x, y, z, w); the CSV's (qw, qx, qy, qz).
    poses.text += ",\"orientation\":{\"x\":"sv;
    json::number(poses.text, row.q_W_B(1, i));
    poses.text += ",\"y\":"sv;
    json::number(poses.text, row.q_W_B(2, i));
    poses.text += ",\"z\":"sv;
    json::number(poses.text, row.q_W_B(3, i));
    poses.text += ",\"w\":"sv;
    json::number(poses.text, row.q_W_B(0, i));
    poses.text += "}}"sv;
    poses.pose_end[i] = poses.text.size();
  }
}

namespace {

void color(std::string& out, std::string_view rgba) {
  out += "{\"r\":"sv;
  out += rgba;
  out += '}';
}

// Colours as the rest of "r":..,"g":..,"b":..,"a":..
constexpr std::string_view kAgentColor = "0.12,\"g\":0.47,\"b\":0.71,\"a\":1";
constexpr std::string_view kLabelColor = "1,\"g\":1,\"b\":1,\"a\":1";  // white
constexpr std::string_view kEdgeColor = "0.6,\"g\":0.6,\"b\":0.6,\"a\":1";
constexpr std::string_view kTargetColor = "1,\"g\":0.6,\"b\":0,\"a\":0.35";
constexpr std::string_view kAxisColors[3] = {"1,\"g\":0,\"b\":0,\"a\":1", "0,\"g\":1,\"b\":0,\"a\":1",
                                        "0,\"g\":0,\"b\":1,\"a\":1"};

/// x rounded to two significant digits (the sizes of the scene: the same digits row after row).
double two_digits(double x) {
  if (!(x > 0.0) || !std::isfinite(x)) return 0.1;
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  return std::round(x / unit) * unit;
}

/// The smallest edge length of the normalised target (1 without edges).
double shortest_target_edge(const RunInfo& run) {
  double shortest = std::numeric_limits<double>::infinity();
  for (const auto& [tail, head] : run.edges) {
    if (tail < 0 || head < 0 || tail >= run.target.cols() || head >= run.target.cols()) continue;
    shortest = std::min(shortest, (run.target.col(head) - run.target.col(tail)).norm());
  }
  return std::isfinite(shortest) && shortest > 0.0 ? shortest : 1.0;
}

void entity_start(std::string& out, const std::string& time, const char* id) {
  out += "{\"timestamp\":"sv;
  out += time;
  out += ",\"frame_id\":\"world\",\"id\":\""sv;
  out += id;
  out += "\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[],"
         "\"arrows\":[],\"cubes\":[],\"spheres\":[";
}

void identity_pose(std::string& out) {
  out += "{\"position\":{\"x\":0,\"y\":0,\"z\":0},\"orientation\":"sv;
  out += kIdentityOrientation;
  out += '}';
}

/// A LINE_LIST in pose `pose` (JSON text; empty: the identity, the world frame) over `points`
/// (JSON text of the points, comma separated) drawing the run's edges by index.
void edge_lines(std::string& out, const RunInfo& run, std::string_view pose,
                std::string_view points, const std::string& thickness, std::string_view rgba) {
  out += "{\"type\":2,\"pose\":"sv;
  if (pose.empty()) {
    identity_pose(out);
  } else {
    out += pose;
  }
  out += ",\"thickness\":"sv;
  out += thickness;
  out += ",\"scale_invariant\":false,\"points\":["sv;
  out += points;
  out += "],\"color\":"sv;
  color(out, rgba);
  out += ",\"colors\":[],\"indices\":["sv;
  bool first = true;
  for (const auto& [tail, head] : run.edges) {
    if (!first) out += ',';
    first = false;
    json::integer(out, tail);
    out += ',';
    json::integer(out, head);
  }
  out += "]}"sv;
}

/// x rounded to m decimals, given 10^m (k / 10^m, the double nearest the decimal k 10^-m,
/// whose shortest text is short).
double rounded(double x, double p10) { return std::round(x * p10) / p10; }

/// 10^m for m decimals, m within [0, 22] (where 10^m is exact).
double power_of_ten(double m) { return std::pow(10.0, std::clamp(m, 0.0, 22.0)); }

void entity_end(std::string& out) { out += ",\"triangles\":[],\"texts\":["sv; }

}  // namespace

void formation_message(const RunInfo& run, const Row& row, const PoseTexts& poses,
                       std::string& out, GhostPoints& ghost) {
  const int n = static_cast<int>(row.p_W.cols());
  std::string time;
  json::time(time, log_time_ns(row.t));
  // Sizes from the formation's current scale and its target's shortest edge.
  const double diameter = two_digits(0.25 * shortest_target_edge(run) * row.scale);
  std::string size, axis, thickness;
  json::number(size, diameter);
  json::number(axis, 2.0 * diameter);
  json::number(thickness, two_digits(0.12 * diameter));
  const bool axes = run.law == "frameless";
  // What follows an agent's pose in its axes: the same for every agent.
  // The axes' points: the origin and the tips of e_x, e_y (and e_z in 3-D), each line from
  // the origin (white, inside the sphere) to its tip (red, green, blue).
  std::string axes_tail = ",\"thickness\":";
  axes_tail += thickness;
  axes_tail += ",\"scale_invariant\":false,\"points\":[{\"x\":0,\"y\":0,\"z\":0}"sv;
  const int count = run.dimension == 2 ? 2 : 3;
  for (int k = 0; k < count; ++k) {
    axes_tail += ",{\"x\":"sv;
    axes_tail += k == 0 ? axis : "0";
    axes_tail += ",\"y\":"sv;
    axes_tail += k == 1 ? axis : "0";
    axes_tail += ",\"z\":"sv;
    axes_tail += k == 2 ? axis : "0";
    axes_tail += '}';
  }
  axes_tail += "],\"color\":"sv;
  color(axes_tail, kLabelColor);
  axes_tail += ",\"colors\":["sv;
  color(axes_tail, kLabelColor);
  for (int k = 0; k < count; ++k) {
    axes_tail += ',';
    color(axes_tail, kAxisColors[k]);
  }
  axes_tail += count == 2 ? "],\"indices\":[0,1,0,2]}"sv : "],\"indices\":[0,1,0,2,0,3]}"sv;

  out.clear();
  out += "{\"deletions\":[],\"entities\":["sv;
  // Entity "agents": a sphere and a label each; under law (19) the body axes too.
  entity_start(out, time, "agents");
  for (int i = 0; i < n; ++i) {
    if (i) out += ',';
    // The sphere at the agent's pose, attitude included (a sphere looks the same turned): the
    // text of /agents' pose again, which the chunk's compression stores as one match.
    out += "{\"pose\":"sv;
    out += poses.pose(i);
    out += ",\"size\":{\"x\":"sv;
    out += size;
    out += ",\"y\":"sv;
    out += size;
    out += ",\"z\":"sv;
    out += size;
    out += "},\"color\":"sv;
    color(out, kAgentColor);
    out += '}';
  }
  out += "],\"cylinders\":[],\"lines\":["sv;
  if (axes) {
    for (int i = 0; i < n; ++i) {
      if (i) out += ',';
      // The body axes e_x, e_y, e_z of B_i: a LINE_LIST in the agent's own pose.
      out += "{\"type\":2,\"pose\":"sv;
      out += poses.pose(i);
      out += axes_tail;
    }
  }
  out += ']';
  entity_end(out);
  out += "],\"models\":[]},"sv;

  // Entity "edges": the sensing graph, one LINE_LIST indexing the agents' positions.
  std::string points;
  for (int i = 0; i < n; ++i) {
    if (i) points += ',';
    points += poses.position(i);
  }
  entity_start(out, time, "edges");
  out += "],\"cylinders\":[],\"lines\":["sv;
  edge_lines(out, run, "", points, thickness, kEdgeColor);
  out += ']';
  entity_end(out);
  out += "],\"models\":[]},"sv;

  // Entity "target": the target formation p* (normalised) at the current centroid and scale,
  // turned by the agents' mean attitude under law (19), whose bearings are in the body frames
  // (the formation converges to p* up to the common attitude the agents synchronise to). The
  // centroid and the attitude are the primitive's pose; its points are p* times the scale
  // rounded to three digits (the scale moves by O(dt) a step, Zhao & Zelazo Thm 13): a picture,
  // whose points stay the same text from row to row while the scale does not visibly change.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (axes && n > 0) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      sum += rotation_from_quaternion(Eigen::Vector4d(row.q_W_B.col(i)));
    }
    R = nearest_rotation(sum);  // the chordal mean
  }
  const Eigen::Vector4d q = quaternion_from_rotation(R);
  std::string pose = "{\"position\":";
  point(pose, row.centroid_W.x(), row.centroid_W.y(), row.centroid_W.z());
  pose += ",\"orientation\":{\"x\":"sv;
  json::number(pose, q(1));
  pose += ",\"y\":"sv;
  json::number(pose, q(2));
  pose += ",\"z\":"sv;
  json::number(pose, q(3));
  pose += ",\"w\":"sv;
  json::number(pose, q(0));
  pose += "}}"sv;
  const double magnitude =
      row.scale > 0.0 && std::isfinite(row.scale) ? std::floor(std::log10(row.scale)) : 0.0;
  const double scale = rounded(row.scale, power_of_ten(2.0 - magnitude));  // three digits
  const double p10 = power_of_ten(6.0 - magnitude);
  if (!(scale == ghost.scale && p10 == ghost.p10)) {
    ghost.scale = scale;
    ghost.p10 = p10;
    ghost.text.clear();
    for (int i = 0; i < n && i < run.target.cols(); ++i) {
      if (i) ghost.text += ',';
      const Eigen::Vector3d p = scale * run.target.col(i);
      point(ghost.text, rounded(p.x(), p10), rounded(p.y(), p10), rounded(p.z(), p10));
    }
  }
  entity_start(out, time, "target");
  out += "],\"cylinders\":[],\"lines\":["sv;
  edge_lines(out, run, pose, ghost.text, thickness, kTargetColor);
  out += ']';
  entity_end(out);
  out += "],\"models\":[]}]}"sv;
}

void agents_message(const Row& row, const PoseTexts& poses, std::string& out) {
  out.clear();
  out += "{\"timestamp\":"sv;
  json::time(out, log_time_ns(row.t));
  out += ",\"frame_id\":\"world\",\"poses\":["sv;
  for (int i = 0; i < static_cast<int>(poses.pose_begin.size()); ++i) {
    if (i) out += ',';
    out += poses.pose(i);
  }
  out += "]}"sv;
}

void encode_agents(const Row& row, std::string& out) {
  PoseTexts poses;
  make_pose_texts(row, poses);
  agents_message(row, poses, out);
}

void encode_formation(const RunInfo& run, const Row& row, std::string& out) {
  PoseTexts poses;
  make_pose_texts(row, poses);
  GhostPoints ghost;
  formation_message(run, row, poses, out, ghost);
}

}  // namespace sextant::record
