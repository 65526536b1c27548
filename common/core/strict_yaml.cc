#include "common/core/strict_yaml.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/file.h"

namespace gtos::yaml {
namespace {

std::string Line(const YAML::Mark& m) {
  return m.is_null() ? std::string() : " at line " + std::to_string(m.line + 1);
}

// Walks the whole tree: keys are unique plain scalars, the node count is bounded.
void Check(const YAML::Node& n, const std::string& where, long* count, int depth) {
  if (++*count > kMaxYamlNodes) {
    throw Error(where + ": more than " + std::to_string(kMaxYamlNodes) +
                " YAML nodes (aliases count every time they are used); a GTOS YAML file is small");
  }
  if (depth > 64) throw Error(where + ": YAML nested deeper than 64 levels" + Line(n.Mark()));
  if (n.IsSequence()) {
    for (const YAML::Node& e : n) Check(e, where, count, depth + 1);
  } else if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const YAML::Node& k = kv.first;
      if (!k.IsScalar()) {
        throw Error(where + ": a mapping key" + Line(k.Mark()) +
                    " is a list, a mapping or null; keys must be plain names (write 'name: value')");
      }
      if (!seen.insert(k.Scalar()).second) {
        throw Error(where + ": key '" + Quote(k.Scalar()) + "' appears twice in one mapping" + Line(k.Mark()) +
                    "; keep one");
      }
      Check(kv.second, where, count, depth + 1);
    }
  }
}

std::string Got(const YAML::Node& v) {
  if (!v.IsDefined()) return "nothing";
  if (v.IsNull()) return "an empty value";
  if (v.IsSequence()) return "a list";
  if (v.IsMap()) return "a mapping";
  return std::string("'").append(Quote(v.Scalar())).append("'");
}

}  // namespace

std::string Quote(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= 80) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  return out;
}

Document Parse(const std::string& text, const std::string& where) {
  Document d;
  d.where = where;
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw Error(where + ": malformed YAML" + Line(e.mark) + ": " + Quote(e.msg));
  }
  if (docs.size() > 1) {
    throw Error(where + ": holds " + std::to_string(docs.size()) +
                " YAML documents (separated by '---'); a GTOS YAML file holds one");
  }
  d.root = docs.empty() ? YAML::Node(YAML::NodeType::Null) : docs.front();
  long count = 0;
  try {
    Check(d.root, where, &count, 0);
  } catch (const YAML::Exception& e) {
    throw Error(where + ": malformed YAML" + Line(e.mark) + ": " + Quote(e.msg));
  }
  return d;
}

Document Load(const std::filesystem::path& path, std::string_view what) {
  return Parse(ReadRegularFile(path, what, kMaxYamlBytes), path.string());
}

std::vector<std::pair<std::string, YAML::Node>> Entries(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) throw Error(key + ": expected a mapping of 'name: value' lines, got " + Got(map));
  std::vector<std::pair<std::string, YAML::Node>> out;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) throw Error(key + ": keys must be plain names");
    out.emplace_back(kv.first.Scalar(), kv.second);
  }
  return out;
}

double Number(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected a number, got nothing");
  double x = 0.0;
  if (!v.IsScalar() || !ParseDouble(v.Scalar(), &x)) throw Error(key + ": expected a number, got " + Got(v));
  if (!std::isfinite(x)) throw Error(key + ": expected a finite number, got " + Got(v));
  return x;
}

int Integer(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected an integer, got nothing");
  if (!v.IsScalar()) throw Error(key + ": expected an integer, got " + Got(v));
  const std::string& t = v.Scalar();
  std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
  bool ok = i < t.size() && t.size() - i <= 10;
  for (std::size_t j = i; ok && j < t.size(); ++j) ok = t[j] >= '0' && t[j] <= '9';
  const long long x = ok ? std::stoll(t) : 0;
  if (!ok || x < -2147483648LL || x > 2147483647LL) throw Error(key + ": expected an integer, got " + Got(v));
  return static_cast<int>(x);
}

std::uint64_t Unsigned63(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected an integer, got nothing");
  const std::string t = v.IsScalar() ? v.Scalar() : std::string();
  bool ok = v.IsScalar() && !t.empty() && t.size() <= 19;
  for (char ch : t) ok = ok && ch >= '0' && ch <= '9';
  if (!ok) throw Error(key + ": expected an integer in [0, 9223372036854775807], got " + Got(v));
  const unsigned long long x = std::stoull(t);
  if (x > 9223372036854775807ULL) throw Error(key + ": expected an integer in [0, 9223372036854775807], got " + Got(v));
  return x;
}

bool Boolean(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected true or false, got nothing");
  if (v.IsScalar()) {
    try {
      return v.as<bool>();
    } catch (const YAML::Exception&) {
    }
  }
  throw Error(key + ": expected true or false, got " + Got(v));
}

std::string String(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected a string, got nothing");
  if (!v.IsScalar()) throw Error(key + ": expected a scalar value, got " + Got(v));
  return v.Scalar();
}

std::vector<int> IntegerList(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected a list of integers, got nothing");
  if (!v.IsSequence()) throw Error(key + ": expected a list of integers, e.g. [2048], got " + Got(v));
  std::vector<int> out;
  for (const YAML::Node& e : v) out.push_back(Integer(e, key));
  return out;
}

std::vector<double> NumberList(const YAML::Node& v, const std::string& key) {
  // A missing key of a non-const node is an invalid node (yaml-cpp throws on any query but this).
  if (!v.IsDefined()) throw Error(key + ": expected a list of numbers, got nothing");
  if (!v.IsSequence()) throw Error(key + ": expected a list of numbers, got " + Got(v));
  std::vector<double> out;
  for (const YAML::Node& e : v) out.push_back(Number(e, key));
  return out;
}

void CheckRange(double v, double lo, double hi, const std::string& key) {
  if (!(v >= lo && v <= hi)) throw Error(key + " = " + FormatExact(v) + " is outside [" + FormatExact(lo) + ", " + FormatExact(hi) + "]");
}

void CheckRange(long long v, long long lo, long long hi, const std::string& key) {
  if (v < lo || v > hi) {
    throw Error(key + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

}  // namespace gtos::yaml
