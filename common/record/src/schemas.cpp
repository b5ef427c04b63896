#include "schemas.h"

#include <nlohmann/json.hpp>

namespace sextant::record {

namespace {

using nlohmann::json;

json number(const char* description = nullptr) {
  json s = {{"type", "number"}};
  if (description) s["description"] = description;
  return s;
}
json integer(const char* description = nullptr) {
  json s = {{"type", "integer"}};
  if (description) s["description"] = description;
  return s;
}
json text(const char* description = nullptr) {
  json s = {{"type", "string"}};
  if (description) s["description"] = description;
  return s;
}
json boolean() { return {{"type", "boolean"}}; }
json array(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
/// An object with these properties, every one required.
json object(const char* title, json properties) {
  json required = json::array();
  for (auto& [key, value] : properties.items()) required.push_back(key);
  json s = {{"type", "object"}, {"properties", std::move(properties)}, {"required", required}};
  if (title) s["title"] = title;
  return s;
}

json time() {
  return object("time", {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                         {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}});
}
json vector3(const char* title) {
  return object(title, {{"x", number()}, {"y", number()}, {"z", number()}});
}
json quaternion() {
  return object("foxglove.Quaternion",
                {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
}
json pose() {
  return object("foxglove.Pose",
                {{"position", vector3("foxglove.Vector3")}, {"orientation", quaternion()}});
}
json color() {
  return object("foxglove.Color", {{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}});
}
/// An array Sextant always writes empty (its items are Foxglove's primitive `title`).
json empty_array(const char* title) {
  return {{"type", "array"}, {"maxItems", 0}, {"description", std::string("Always empty here (") + title + ")"}};
}

}  // namespace

std::string poses_in_frame_schema() {
  json s = object("foxglove.PosesInFrame",
                  {{"timestamp", time()}, {"frame_id", text("Frame of reference: world")},
                   {"poses", array(pose())}});
  s["description"] = "Every agent's position and attitude R_W_B in the world frame, agent i at index i";
  return s.dump();
}

std::string scene_update_schema() {
  const json sphere = object("foxglove.SpherePrimitive",
                             {{"pose", pose()}, {"size", vector3("foxglove.Vector3")},
                              {"color", color()}});
  const json line = object("foxglove.LinePrimitive",
                           {{"type", integer("0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST")},
                            {"pose", pose()},
                            {"thickness", number()},
                            {"scale_invariant", boolean()},
                            {"points", array(vector3("foxglove.Point3"))},
                            {"color", color()},
                            {"colors", array(color())},
                            {"indices", array({{"type", "integer"}, {"minimum", 0}})}});
  const json label = object("foxglove.TextPrimitive",
                            {{"pose", pose()}, {"billboard", boolean()}, {"font_size", number()},
                             {"scale_invariant", boolean()}, {"color", color()}, {"text", text()}});
  const json entity = object(
      "foxglove.SceneEntity",
      {{"timestamp", time()},
       {"frame_id", text()},
       {"id", text("agents, edges or target")},
       {"lifetime", time()},
       {"frame_locked", boolean()},
       {"metadata", array(object("foxglove.KeyValuePair", {{"key", text()}, {"value", text()}}))},
       {"arrows", empty_array("foxglove.ArrowPrimitive")},
       {"cubes", empty_array("foxglove.CubePrimitive")},
       {"spheres", array(sphere)},
       {"cylinders", empty_array("foxglove.CylinderPrimitive")},
       {"lines", array(line)},
       {"triangles", empty_array("foxglove.TriangleListPrimitive")},
       {"texts", array(label)},
       {"models", empty_array("foxglove.ModelPrimitive")}});
  json s = object("foxglove.SceneUpdate",
                  {{"deletions", empty_array("foxglove.SceneEntityDeletion")},
                   {"entities", array(entity)}});
  s["description"] =
      "The formation: entity agents (a sphere, a label and, under law (19), the body axes of each "
      "agent), edges (the sensing graph), target (the target formation at the current centroid, "
      "scale and mean attitude)";
  return s.dump();
}

std::string log_schema() {
  json s = object("foxglove.Log",
                  {{"timestamp", time()},
                   {"level", integer("1 DEBUG, 2 INFO, 3 WARNING, 4 ERROR, 5 FATAL")},
                   {"message", text("The events.jsonl line")},
                   {"name", text("The event's kind")},
                   {"file", text()},
                   {"line", {{"type", "integer"}, {"minimum", 0}}}});
  s["description"] = "One events.jsonl line";
  return s.dump();
}

std::string errors_schema() {
  json s = object(
      "sextant.Errors",
      {{"timestamp", time()},
       {"t", number("Simulated time, s")},
       {"step", integer()},
       {"bearing_error", number("max over edges and both ends of |g_ij - g*_ij| (errors.csv)")},
       {"sync_error", number("max over pairs of |Q_i^T Q_j - I|_F (errors.csv)")},
       {"centroid_drift", number("|centroid(t) - centroid(0)|")},
       {"scale_drift", number("|scale(t) - scale(0)|")},
       {"min_distance", number("The smallest distance between two agents")}});
  s["description"] = "The formation's errors at one recorded step";
  return s.dump();
}

std::string agent_status_schema() {
  json s = object("sextant.AgentStatus",
                  {{"timestamp", time()},
                   {"t", number("Simulated time, s")},
                   {"agent", integer()},
                   {"state", {{"type", "string"},
                              {"enum", {"starting", "ready", "lost", "back", "frozen"}}}},
                   {"reason", text("What changed it (the event's kind or reason)")},
                   {"late", integer("Commands applied late so far (realtime)")},
                   {"stale", integer("Commands too old to apply so far (realtime)")},
                   {"missing", integer("Answers missing so far (lockstep deadlines missed)")}});
  s["description"] = "An agent's life and counts, written when they change";
  return s.dump();
}

}  // namespace sextant::record
