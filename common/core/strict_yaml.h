// The one strict-YAML reader of GTOS, used by every YAML file it reads: run and train configs
// (common/config), agent files (common/planner/agent), vehicle files (common/sim/vehicle) and
// ROS map YAMLs (common/track/occupancy_map). It lives in common/core (library gtos_yaml, the
// only core target that links yaml-cpp) because every one of those areas depends on core and
// nothing else they share: track, sim, planner and config may all use it without a new edge
// between areas (tests/layering/rules.txt).
//
// What "strict" means, for every file:
//  - a regular file only (a FIFO does not block, a directory is refused), at most 1 MiB;
//  - exactly one YAML document (a second "---" document is refused, not ignored);
//  - every mapping key a plain scalar (`[1, 2]: 3` and null keys are refused), no key twice in
//    one mapping (yaml-cpp would keep both, and readers disagreed which one wins);
//  - at most 100,000 nodes (aliases included: an alias bomb is refused, not expanded);
//  - every yaml-cpp exception, and every wrong type, becomes one gtos::Error line naming the
//    file, the key and what to write instead; numbers must be finite.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace gtos::yaml {

inline constexpr std::size_t kMaxYamlBytes = std::size_t{1} << 20;
inline constexpr long kMaxYamlNodes = 100000;

// A parsed, checked document. `where` is the file name used in every message.
struct Document {
  std::string where;
  YAML::Node root;  // Null for an empty file
};

// Reads `path` (ReadRegularFile; `what` names its role, e.g. "agent file") and parses it.
Document Load(const std::filesystem::path& path, std::string_view what);
// Parses text; `where` names its origin in messages.
Document Parse(const std::string& text, const std::string& where);

// `s` for a message: one line, printable ASCII, control bytes as \xHH, cut after 80 bytes.
std::string Quote(std::string_view s);

// The entries of a mapping, keys as strings (Parse has checked they are unique scalars), in file
// order. `map` must be a mapping; `key` ("<file>: train") names it in the error otherwise.
std::vector<std::pair<std::string, YAML::Node>> Entries(const YAML::Node& map, const std::string& key);

// Typed scalar values. `key` is the full message prefix, "<file>: <section>.<name>". Each throws
// gtos::Error("<key>: expected <type>, got '<text>'") on a wrong type or a non-scalar value.
double Number(const YAML::Node& v, const std::string& key);  // finite
int Integer(const YAML::Node& v, const std::string& key);
std::uint64_t Unsigned63(const YAML::Node& v, const std::string& key);  // decimal digits, <= 2^63 - 1
bool Boolean(const YAML::Node& v, const std::string& key);
std::string String(const YAML::Node& v, const std::string& key);  // any scalar, as written
std::vector<int> IntegerList(const YAML::Node& v, const std::string& key);
std::vector<double> NumberList(const YAML::Node& v, const std::string& key);

// Throws gtos::Error("<key> = <v> is outside [lo, hi]") unless lo <= v <= hi (NaN is outside).
void CheckRange(double v, double lo, double hi, const std::string& key);
void CheckRange(long long v, long long lo, long long hi, const std::string& key);

}  // namespace gtos::yaml
