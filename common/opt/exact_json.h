// Exact JSON encoding of optimizer state (internal to gtos_opt). Doubles are written as C99
// hex-float strings ("0x1.8p+1", "-0x0p+0", "inf", "nan"), which strtod parses back to the same
// bits, so a restored optimizer continues bitwise identically. Integers stay JSON integers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace gtos::opt::exact_json {

nlohmann::json Double(double x);
nlohmann::json Vector(const Eigen::VectorXd& v);
nlohmann::json Matrix(const Eigen::MatrixXd& m);  // {"rows","cols","data" (column-major)}
nlohmann::json Doubles(const std::vector<double>& v);

// Readers throw gtos::Error naming `field` when the value is missing or malformed.
double ReadDouble(const nlohmann::json& j, const std::string& field);
Eigen::VectorXd ReadVector(const nlohmann::json& j, const std::string& field);
Eigen::MatrixXd ReadMatrix(const nlohmann::json& j, const std::string& field);
std::vector<double> ReadDoubles(const nlohmann::json& j, const std::string& field);
std::int64_t ReadInt(const nlohmann::json& j, const std::string& field);
std::uint64_t ReadU64(const nlohmann::json& j, const std::string& field);  // stored as hex string
nlohmann::json U64(std::uint64_t x);
const nlohmann::json& Field(const nlohmann::json& obj, const std::string& key,
                            const std::string& context);
nlohmann::json Parse(const std::string& text, const std::string& context);

}  // namespace gtos::opt::exact_json
