#include "common/opt/exact_json.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "common/core/error.h"

namespace gtos::opt::exact_json {

nlohmann::json Double(double x) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%a", x);
  return std::string(buf);
}

nlohmann::json Vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(Double(v[i]));
  return a;
}

nlohmann::json Doubles(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(Double(x));
  return a;
}

nlohmann::json Matrix(const Eigen::MatrixXd& m) {
  nlohmann::json data = nlohmann::json::array();
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) data.push_back(Double(m(r, c)));
  return {{"rows", m.rows()}, {"cols", m.cols()}, {"data", data}};
}

nlohmann::json U64(std::uint64_t x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(x));
  return std::string(buf);
}

double ReadDouble(const nlohmann::json& j, const std::string& field) {
  if (!j.is_string())
    throw Error("optimizer state: " + field + " must be a hex-float string (e.g. \"0x1p+0\")");
  const std::string s = j.get<std::string>();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw Error("optimizer state: " + field + " = \"" + s + "\" is not a hex-float number");
  return x;
}

Eigen::VectorXd ReadVector(const nlohmann::json& j, const std::string& field) {
  if (!j.is_array()) throw Error("optimizer state: " + field + " must be an array of hex floats");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = ReadDouble(j[i], field + "[" + std::to_string(i) + "]");
  return v;
}

std::vector<double> ReadDoubles(const nlohmann::json& j, const std::string& field) {
  const Eigen::VectorXd v = ReadVector(j, field);
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::MatrixXd ReadMatrix(const nlohmann::json& j, const std::string& field) {
  const std::int64_t rows = ReadInt(Field(j, "rows", field), field + ".rows");
  const std::int64_t cols = ReadInt(Field(j, "cols", field), field + ".cols");
  const Eigen::VectorXd data = ReadVector(Field(j, "data", field), field + ".data");
  if (rows < 0 || cols < 0 || data.size() != rows * cols)
    throw Error("optimizer state: " + field + " has " + std::to_string(data.size()) +
                " entries, expected rows*cols = " + std::to_string(rows * cols));
  return Eigen::Map<const Eigen::MatrixXd>(data.data(), rows, cols);
}

std::int64_t ReadInt(const nlohmann::json& j, const std::string& field) {
  if (!j.is_number_integer()) throw Error("optimizer state: " + field + " must be an integer");
  return j.get<std::int64_t>();
}

std::uint64_t ReadU64(const nlohmann::json& j, const std::string& field) {
  if (!j.is_string()) throw Error("optimizer state: " + field + " must be a hex string 0x...");
  const std::string s = j.get<std::string>();
  char* end = nullptr;
  const unsigned long long x = std::strtoull(s.c_str(), &end, 16);
  if (s.empty() || end != s.c_str() + s.size())
    throw Error("optimizer state: " + field + " = \"" + s + "\" is not a hex integer");
  return static_cast<std::uint64_t>(x);
}

const nlohmann::json& Field(const nlohmann::json& obj, const std::string& key,
                            const std::string& context) {
  if (!obj.is_object() || !obj.contains(key))
    throw Error("optimizer state: missing field " + context + "." + key +
                " (was the state written by this version of gtos?)");
  return obj.at(key);
}

nlohmann::json Parse(const std::string& text, const std::string& context) {
  // Depth-limited: objective_space.json also arrives from the bus, as a job's asset (issue 25).
  constexpr int kMaxDepth = 64;
  const nlohmann::json::parser_callback_t depth = [&](int d, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (d > kMaxDepth) throw Error(context + ": JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
    return true;
  };
  try {
    return nlohmann::json::parse(text, depth);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(context + ": not valid JSON (" + std::string(e.what()) + "); pass the text from SaveState()");
  }
}

}  // namespace gtos::opt::exact_json
