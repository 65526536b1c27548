#include "common/planner/agent.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>

#include "common/core/error.h"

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
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error(file + ": agent file not found");
  } catch (const YAML::Exception& e) {
    throw Error(file + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw Error(file + ": expected a mapping with keys gamma, w_mc, ..., w_v2");
  AgentParams a;
  std::array<bool, AgentParams::kDim> seen{};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    int idx = -1;
    for (int i = 0; i < AgentParams::kDim; ++i) {
      if (key == AgentParams::kNames[i]) idx = i;
    }
    if (idx < 0) {
      throw Error(file + ": unknown key '" + key + "' (expected gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2)");
    }
    try {
      a.theta[idx] = kv.second.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(file + ": '" + key + "' must be a number");
    }
    seen[idx] = true;
  }
  for (int i = 0; i < AgentParams::kDim; ++i) {
    if (!seen[i]) throw Error(file + ": missing key '" + std::string(AgentParams::kNames[i]) + "'");
  }
  a.Validate(file);
  return a;
}

}  // namespace gtos
