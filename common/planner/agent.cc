#include "common/planner/agent.h"

#include <cmath>
#include <cstdio>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/strict_yaml.h"

namespace gtos {

void AgentParams::Validate(const std::string& where) const {
  for (int i = 0; i < kDim; ++i) {
    const double v = theta[i];
    if (!std::isfinite(v) || v < Lower(i) || v > Upper(i)) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), ": '%s' = %g is outside [%g, %g]", kNames[i], v, Lower(i), Upper(i));
      throw Error(where + buf);
    }
  }
}

std::string AgentParams::ToYaml() const {
  std::string out;
  char buf[96];
  for (int i = 0; i < kDim; ++i) {
    std::snprintf(buf, sizeof(buf), "%s: %.17g\n", kNames[i], theta[i]);
    out += buf;
  }
  return out;
}

AgentParams LoadAgentParams(const std::filesystem::path& path) {
  const std::string file = path.string();
  // Strict YAML (common/core/strict_yaml.h): a regular file, one document, unique plain keys.
  const yaml::Document doc = yaml::Load(path, "agent file");
  if (!doc.root.IsMap()) throw Error(file + ": expected a mapping with keys gamma, w_mc, ..., w_v2");
  AgentParams a;
  std::array<bool, AgentParams::kDim> seen{};
  for (const auto& [key, value] : yaml::Entries(doc.root, file)) {
    int idx = -1;
    for (int i = 0; i < AgentParams::kDim; ++i) {
      if (key == AgentParams::kNames[i]) idx = i;
    }
    if (idx < 0) {
      throw Error(file + ": unknown key '" + yaml::Quote(key) +
                  "' (expected gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2)");
    }
    double x = 0.0;
    if (!value.IsScalar() || !ParseDouble(value.Scalar(), &x) || !std::isfinite(x)) {
      throw Error(file + ": '" + key + "' must be a number, got " +
                  (value.IsScalar() ? std::string("'").append(yaml::Quote(value.Scalar())).append("'") : std::string("a list or mapping")));
    }
    a.theta[idx] = x;
    seen[idx] = true;
  }
  for (int i = 0; i < AgentParams::kDim; ++i) {
    if (!seen[i]) throw Error(file + ": missing key '" + std::string(AgentParams::kNames[i]) + "'");
  }
  a.Validate(file);
  return a;
}

}  // namespace gtos
