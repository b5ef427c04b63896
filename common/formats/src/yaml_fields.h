// Internal to sextant::formats: reading YAML maps with messages that name the file and the
// field, the bounds of fields, and the formation node shared by formation and scenario files.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sextant/base/error.h"
#include "sextant/model/scenario.h"

namespace sextant::yaml_fields {

// Bounds of fields that have no natural one: far beyond any scenario, and they keep t / dt and
// the sums of times finite.
constexpr double kMaxSeconds = 1e12;      // times [s]
constexpr double kMaxLength = 1e12;       // lengths [formation units]
constexpr double kMaxMilliseconds = 1e6;  // latencies [ms]
constexpr double kMaxGain = 1e6;
constexpr long kMaxCount = 1000000000;  // agent indices and counts, recording periods
constexpr int kMaxDimension = 16;
// No bound at all: every finite double (rows of bearings, quaternions).
constexpr double kUnbounded = 1e300;
// Coordinates of positions: squared distances of the largest stay far from overflow (|e|^2
// below 4 d 1e200 for d <= 16), and the sums over 10^9 agents of the analyses too. Bearings
// do not depend on the scale, so nothing is lost by writing a formation smaller.
constexpr double kMaxCoordinate = 1e100;
// The largest DDS domain id: the RTPS port of a participant, 7400 + 250 domain + offsets,
// must fit into 16 bits.
constexpr long kMaxDomain = 232;

// Given unit vectors (bearings, quaternions) may be off by this much in norm (written in
// decimal); they are normalised.
constexpr double kUnitNormTolerance = 1e-6;
// Two agents closer than this (relative to the size of the configuration) coincide.
constexpr double kCoincidentTolerance = 1e-12;
// A 2-D orientation's quaternion may tilt the z axis by this much.
constexpr double kPlanarTolerance = 1e-9;
// Bearings solved from a file must reproduce it to this residual, or they are infeasible.
constexpr double kFeasibleResidual = 1e-6;

// Angles are written in degrees; the model holds radians.
inline double radians(double degrees) { return degrees * M_PI / 180.0; }

/// A node as it was written (flow style, at most 80 characters), or "nothing".
std::string show(const YAML::Node& node);

// A YAML map being read: remembers the file and the dotted path for messages, and which keys
// were consumed so that unknown keys (typos) are errors.
class Fields {
 public:
  Fields(const YAML::Node& node, std::string file, std::string path)
      : node_(node), file_(std::move(file)), path_(std::move(path)) {
    if (!node_.IsMap()) fail(path_.empty() ? "document" : path_, "must be a mapping", node_);
  }

  [[noreturn]] void fail(const std::string& field, const std::string& what,
                         const YAML::Node& value) const {
    throw InputError(file_ + ": " + field + ": " + what + " (got " + show(value) + ")");
  }
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(file_ + ": " + field + ": " + what);
  }
  std::string name(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const std::string& file() const { return file_; }

  bool has(const std::string& key) {
    used_.insert(key);
    return node_[key].IsDefined() && !node_[key].IsNull();
  }
  YAML::Node get(const std::string& key) {
    used_.insert(key);
    return node_[key];
  }
  YAML::Node require(const std::string& key) {
    if (!has(key)) fail(name(key), "is required");
    return get(key);
  }

  double number(const std::string& key, double fallback, double min, double max,
                bool open_min = false) {
    if (!has(key)) return fallback;
    return number_of(get(key), name(key), min, max, open_min);
  }
  double required_number(const std::string& key, double min, double max) {
    return number_of(require(key), name(key), min, max);
  }
  /// An angle written in degrees, in radians (`fallback` is in radians).
  double angle(const std::string& key, double fallback, double min_deg, double max_deg) {
    if (!has(key)) return fallback;
    return radians(number_of(get(key), name(key), min_deg, max_deg));
  }
  double number_of(const YAML::Node& value, const std::string& field, double min, double max,
                   bool open_min = false) const {
    double x;
    if (!value.IsScalar() || !YAML::convert<double>::decode(value, x)) {
      fail(field, "must be a number", value);
    }
    if (!std::isfinite(x)) fail(field, "must be finite", value);
    if (x < min || x > max || (open_min && x == min)) {
      std::ostringstream range;
      range << "must be " << (open_min ? "> " : ">= ") << min;
      if (max < kUnbounded) range << " and <= " << max;
      fail(field, range.str(), value);
    }
    return x;
  }
  long integer(const std::string& key, long fallback, long min, long max) {
    if (!has(key)) return fallback;
    return integer_of(get(key), name(key), min, max);
  }
  long required_integer(const std::string& key, long min, long max) {
    return integer_of(require(key), name(key), min, max);
  }
  long integer_of(const YAML::Node& value, const std::string& field, long min, long max) const {
    long x;
    if (!value.IsScalar() || !YAML::convert<long>::decode(value, x)) {
      fail(field, "must be an integer", value);
    }
    if (x < min || x > max) {
      fail(field, "must be in " + std::to_string(min) + ".." + std::to_string(max), value);
    }
    return x;
  }
  std::string text(const std::string& key, const std::string& fallback) {
    if (!has(key)) return fallback;
    const YAML::Node value = get(key);
    if (!value.IsScalar()) fail(name(key), "must be a string", value);
    return value.as<std::string>();
  }
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed) {
    const std::string value = text(key, fallback);
    for (const std::string& a : allowed) {
      if (a == value) return value;
    }
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : " | ") + a;
    fail(name(key), "must be one of " + list, get(key));
  }
  /// The value of `values` that `name_of` (the model's name of each) calls `key`, or `fallback`.
  template <typename Enum, size_t N>
  Enum choice_of(const std::string& key, Enum fallback, const std::array<Enum, N>& values,
                 const char* (*name_of)(Enum)) {
    std::vector<std::string> names;
    for (Enum value : values) names.push_back(name_of(value));
    const std::string chosen = choice(key, name_of(fallback), names);
    for (Enum value : values) {
      if (chosen == name_of(value)) return value;
    }
    SEXTANT_DEMAND(false);  // choice() returns one of the names
    return fallback;
  }

  /// Unknown keys are errors: a typo must not silently take a default.
  void finish() const {
    for (const auto& item : node_) {
      // A key written as a list or a map (`[x]: 1`, `? {a: 1}`) is no field name.
      if (!item.first.IsScalar()) {
        fail(path_.empty() ? "document" : path_, "a key must be a field name", item.first);
      }
      const std::string key = item.first.as<std::string>();
      if (!used_.count(key)) {
        fail(name(key), "unknown field");
      }
    }
  }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
};

/// A list of `size` numbers at `row`, each in [-bound, bound] (any finite value by default).
Eigen::VectorXd vector_of(const Fields& f, const YAML::Node& row, const std::string& field,
                          int size, double bound = kUnbounded);
/// A non-empty list of rows of `width` numbers in [-bound, bound], one column each.
Eigen::MatrixXd rows_of(const Fields& f, const YAML::Node& list, const std::string& field,
                        int width, double bound = kUnbounded);

/// The YAML document of a file, or an InputError naming it.
YAML::Node load_yaml(const std::string& path);
/// The YAML document of `text`, read as the file `file`, or an InputError naming it.
YAML::Node parse_yaml_text(const std::string& text, const std::string& file);

/// Parses a formation node; `file` and `prefix` (e.g. "formation.") name it in messages.
Formation parse_formation(const YAML::Node& node, const std::string& file,
                          const std::string& prefix);

}  // namespace sextant::yaml_fields
