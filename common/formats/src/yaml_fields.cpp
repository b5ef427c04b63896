#include "yaml_fields.h"

#include <fstream>

namespace sextant::yaml_fields {

std::string show(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  YAML::Emitter out;
  out << YAML::Flow << node;
  std::string text = out.c_str();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return "'" + text + "'";
}

Eigen::VectorXd vector_of(const Fields& f, const YAML::Node& row, const std::string& field,
                          int size, double bound) {
  if (!row.IsSequence()) f.fail(field, "must be a list of " + std::to_string(size) + " numbers", row);
  if (static_cast<int>(row.size()) != size) {
    f.fail(field, "must have " + std::to_string(size) + " numbers, has " +
                      std::to_string(row.size()), row);
  }
  Eigen::VectorXd v(size);
  for (int a = 0; a < size; ++a) {
    v(a) = f.number_of(row[a], field + "[" + std::to_string(a) + "]", -bound, bound);
  }
  return v;
}

Eigen::MatrixXd rows_of(const Fields& f, const YAML::Node& list, const std::string& field,
                        int width, double bound) {
  if (!list.IsSequence() || list.size() == 0) f.fail(field, "must be a non-empty list of rows", list);
  Eigen::MatrixXd out(width, list.size());
  for (size_t i = 0; i < list.size(); ++i) {
    out.col(i) = vector_of(f, list[i], field + "[" + std::to_string(i) + "]", width, bound);
  }
  return out;
}

YAML::Node load_yaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read (missing or not a file)");
  try {
    return YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed YAML: " + e.what());
  }
}

YAML::Node parse_yaml_text(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": malformed YAML: " + e.what());
  }
}

}  // namespace sextant::yaml_fields
