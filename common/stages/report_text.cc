#include "common/stages/report_text.h"

#include <cmath>
#include <cstdio>

#include "common/core/csv.h"
#include "common/core/error.h"

namespace gtos::stages {
using nlohmann::json;
namespace fs = std::filesystem;

json ReadJson(const fs::path& p) {
  const json j = json::parse(ReadFileText(p), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error(p.string() + ": not a JSON object (a stage report)");
  return j;
}

double Num(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::string Fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

std::string MeanSd(const json& j) {
  if (!j.is_object()) return "n/a";
  return Fmt("%.3f", Num(j, "mean")) + " ± " + Fmt("%.3f", Num(j, "sd"));
}

}  // namespace gtos::stages
