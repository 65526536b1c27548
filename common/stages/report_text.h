// What the stages' report sections (common/stages/*.cc: Stage::report) share to read their JSON
// and write their Markdown, and common/report/tables.cc with them.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace gtos::stages {

// A stage report file as a JSON object; throws gtos::Error naming the file otherwise.
nlohmann::json ReadJson(const std::filesystem::path& p);
// j[key] when it is a number, else NaN.
double Num(const nlohmann::json& j, const char* key);
// x by a printf format, "n/a" when it is not finite.
std::string Fmt(const char* format, double x);
// "mean ± sd" of {"mean", "sd"} with 3 decimals, "n/a" when j is not an object.
std::string MeanSd(const nlohmann::json& j);

}  // namespace gtos::stages
