// A stage's section of the run config (run_config.h) and the three walks over its fields.
//
// Each section is a typed struct whose fields one function lists once, Visit(section, visitor):
// the strict reader (YAML → struct: unknown keys, wrong types and out-of-range values are one
// line naming the file and the key), the range checker (struct → errors) and the canonical
// writer (struct → YAML, every key, doubles with 17 significant digits) all walk that list, so
// the three cannot disagree. A stage declares its section in its own file (common/stages/) as
// a VisitedSection over its Visit function; RunConfig holds one value of every declared
// section. Included by the config's own sources and the stages' declarations only (it brings
// yaml-cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include "common/config/run_config.h"
#include "common/config/stage.h"
#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/core/strict_yaml.h"

namespace gtos::config {

// Values in messages, as the canonical file writes them (common/core/csv.h).
inline std::string Num(double x) { return FormatExact(x); }

inline std::string RangeText(double lo, double hi) { return "[" + Num(lo) + ", " + Num(hi) + "]"; }

// Checks ranges of an in-memory config.
struct Checker {
  std::string where, section;
  void Section(const char* name, const auto& body) {
    section = name;
    body();
  }
  std::string Key(const char* key) const { return where + ": " + section + "." + key; }
  void Int(const char* key, int* v, int lo, int hi) const {
    if (*v < lo || *v > hi) {
      throw Error(Key(key) + " = " + std::to_string(*v) + " is outside " + RangeText(lo, hi));
    }
  }
  void Double(const char* key, double* v, double lo, double hi) const {
    if (!std::isfinite(*v) || *v < lo || *v > hi) {
      throw Error(Key(key) + " = " + Num(*v) + " is outside " + RangeText(lo, hi));
    }
  }
  void U64(const char*, std::uint64_t*) const {}
  void String(const char* key, std::string* v) const {
    if (v->empty()) throw Error(Key(key) + " must not be empty");
  }
  void OptionalString(const char*, std::string*) const {}
};

// Strict YAML reader: sections and keys must be known, values of the right type and in range.
struct Reader {
  std::string where;
  YAML::Node root;
  const YAML::Node* node = nullptr;  // the section being read (null: absent)
  std::string section;
  std::vector<std::string> known_sections, known_keys;
  Checker checker{where, ""};

  std::string Key(const std::string& key) const { return where + ": " + section + "." + key; }

  void Section(const char* name, const auto& body) {
    known_sections.emplace_back(name);
    section = name;
    checker.section = name;
    known_keys.clear();
    // Const access: a missing section is not created (and yields an invalid node).
    const YAML::Node n = static_cast<const YAML::Node&>(root)[name];
    if (n && !n.IsNull() && !n.IsMap()) throw Error(where + ": '" + section + "' must be a mapping");
    node = (n && n.IsMap()) ? &n : nullptr;
    body();
    if (node) {
      for (const auto& kv : *node) {
        const std::string key = kv.first.as<std::string>();
        bool ok = false;
        for (const std::string& k : known_keys) ok = ok || k == key;
        if (!ok) {
          std::string list;
          for (const std::string& k : known_keys) list += (list.empty() ? "" : ", ") + k;
          throw Error(Key(yaml::Quote(key)) + ": unknown key (known: " + list + ")");
        }
      }
    }
    node = nullptr;
  }
  YAML::Node Value(const char* key) {
    known_keys.emplace_back(key);
    if (!node) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node v = (*node)[key];
    if (v && !v.IsScalar()) throw Error(Key(key) + ": expected a scalar value");
    return v;
  }
  void Int(const char* key, int* out, int lo, int hi) {
    const YAML::Node v = Value(key);
    if (!v) return;
    try {
      *out = v.as<int>();
    } catch (const YAML::Exception&) {
      throw Error(Key(key) + ": expected an integer, got '" + yaml::Quote(v.Scalar()) + "'");
    }
    checker.Int(key, out, lo, hi);
  }
  void Double(const char* key, double* out, double lo, double hi) {
    const YAML::Node v = Value(key);
    if (!v) return;
    try {
      *out = v.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(Key(key) + ": expected a number, got '" + yaml::Quote(v.Scalar()) + "'");
    }
    checker.Double(key, out, lo, hi);
  }
  void U64(const char* key, std::uint64_t* out) {
    const YAML::Node v = Value(key);
    if (!v) return;
    const std::string t = v.Scalar();
    bool ok = !t.empty() && t.size() <= 19;
    for (char ch : t) ok = ok && ch >= '0' && ch <= '9';
    if (!ok) throw Error(Key(key) + ": expected an integer in [0, 9223372036854775807], got '" + yaml::Quote(t) + "'");
    *out = std::stoull(t);
  }
  void String(const char* key, std::string* out) {
    const YAML::Node v = Value(key);
    if (!v) return;
    *out = v.Scalar();
    checker.String(key, out);
  }
  // A scalar (a comma-separated list) or a YAML sequence of scalars, kept as "a,b,c".
  void OptionalString(const char* key, std::string* out) {
    known_keys.emplace_back(key);
    if (!node) return;
    const YAML::Node v = (*node)[key];
    if (!v || v.IsNull()) return;
    if (v.IsScalar()) {
      *out = v.Scalar();
      return;
    }
    if (!v.IsSequence()) throw Error(Key(key) + ": expected a list of names");
    out->clear();
    for (const auto& item : v) {
      if (!item.IsScalar()) throw Error(Key(key) + ": expected a list of names");
      *out += (out->empty() ? "" : ",") + item.Scalar();
    }
  }
};

struct Writer {
  std::string out;
  void Section(const char* name, const auto& body) {
    out += std::string(name) + ":\n";
    body();
  }
  void Int(const char* key, int* v, int, int) { out += "  " + std::string(key) + ": " + std::to_string(*v) + "\n"; }
  void Double(const char* key, double* v, double, double) { out += "  " + std::string(key) + ": " + Num(*v) + "\n"; }
  void U64(const char* key, std::uint64_t* v) { out += "  " + std::string(key) + ": " + std::to_string(*v) + "\n"; }
  void String(const char* key, std::string* v) {
    // Double-quoted YAML scalar: quotes and backslashes escaped, control characters as \xHH.
    std::string q;
    for (char ch : *v) {
      if (ch == '"' || ch == '\\') {
        q += '\\';
        q += ch;
      } else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) {
        char buf[8];  // a control character (a line break would fold): YAML's \xHH escape
        std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(ch));
        q += buf;
      } else {
        q += ch;
      }
    }
    out += "  " + std::string(key) + ": \"" + q + "\"\n";
  }
  void OptionalString(const char* key, std::string* v) { String(key, v); }
};

// Throws "<where>: <key> = \"v\": expected \"a\", \"b\"" unless v is one of `known`.
inline void OneOf(const std::string& where, const char* key, const std::string& v, std::initializer_list<const char*> known) {
  std::string list;
  for (const char* k : known) {
    if (v == k) return;
    list += (list.empty() ? "\"" : ", \"") + std::string(k) + "\"";
  }
  throw Error(where + ": " + key + " = \"" + v + "\": expected " + list);
}

// One value of a section, type-erased (RunConfig holds these, in the canonical order).
class Section {
 public:
  virtual ~Section() = default;
  virtual std::unique_ptr<Section> Clone() const = 0;
  virtual bool Equals(const Section& other) const = 0;
  virtual void* Data() = 0;  // the typed struct (RunConfig::Get)
  // Reads the section from the config file (absent keys keep their defaults).
  virtual void Read(Reader& r) = 0;
  // Throws gtos::Error ("<where>: <section>.<key> ...") when a value is out of range.
  virtual void Check(Checker& c) const = 0;
  // Appends the canonical YAML of the section.
  virtual void Write(Writer& w) const = 0;
};

// A section's value of type T (equality is T's).
template <class T>
class TypedSection : public Section {
 public:
  T value;
  bool Equals(const Section& other) const override {
    const auto* o = dynamic_cast<const TypedSection<T>*>(&other);
    return o != nullptr && o->value == value;
  }
  void* Data() override { return &value; }
};

// A section read, checked and written by one Visit function: visit(T&, V&) for V = Reader,
// Checker, Writer (a generic lambda over the stage's own template Visit).
template <class T, class VisitFn>
class VisitedSection final : public TypedSection<T> {
 public:
  VisitedSection(std::string name, VisitFn visit) : name_(std::move(name)), visit_(std::move(visit)) {}
  std::unique_ptr<Section> Clone() const override { return std::make_unique<VisitedSection>(*this); }
  void Read(Reader& r) override {
    r.Section(name_.c_str(), [&] { visit_(this->value, r); });
  }
  void Check(Checker& c) const override {
    T copy = this->value;
    c.Section(name_.c_str(), [&] { visit_(copy, c); });
  }
  void Write(Writer& w) const override {
    T copy = this->value;
    w.Section(name_.c_str(), [&] { visit_(copy, w); });
  }

 private:
  std::string name_;
  VisitFn visit_;
};

// The SectionType of a struct T described by visit (see VisitedSection); `name` is the stage's.
template <class T, class VisitFn>
SectionType Visited(const std::string& name, VisitFn visit) {
  return {typeid(T), [name, visit] { return std::make_unique<VisitedSection<T, VisitFn>>(name, visit); }};
}

}  // namespace gtos::config
