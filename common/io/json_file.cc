#include "common/io/json_file.h"

#include <cmath>
#include <set>
#include <vector>

#include "common/core/error.h"
#include "common/io/safe_path.h"

namespace gtos::io {
namespace {

constexpr int kMaxJsonDepth = 64;

}  // namespace

std::string JsonTypeName(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "an integer";
    case nlohmann::json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

nlohmann::json ParseJsonStrict(std::string_view text, const std::string& where) {
  std::vector<std::set<std::string>> keys;  // one set per open object
  const nlohmann::json::parser_callback_t cb = [&](int depth, nlohmann::json::parse_event_t event,
                                                   nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (depth > kMaxJsonDepth) {
      throw Error(where + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    if (event == E::object_start) {
      keys.emplace_back();
    } else if (event == E::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == E::key && !keys.empty() && parsed.is_string()) {
      if (!keys.back().insert(parsed.get<std::string>()).second) {
        throw Error(where + ": key \"" + PrintableName(parsed.get<std::string>()) +
                    "\" appears twice in one object; keep one");
      }
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), cb);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not valid JSON (" + OneLine(e.what()) + ")");
  }
  return j;
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view what, std::size_t max_bytes) {
  return ParseJsonStrict(ReadRegularFile(path, what, max_bytes), path.string());
}

void JsonView::Fail(const std::string& what) const {
  throw Error(where_ + ": " + (path_.empty() ? std::string("the top level") : path_) + " " + what);
}

void JsonView::Expect(std::string_view kind) const {
  const nlohmann::json& j = *j_;
  bool ok = true;
  if (kind == "object") ok = j.is_object();
  else if (kind == "array") ok = j.is_array();
  else if (kind == "string") ok = j.is_string();
  else if (kind == "integer") ok = j.is_number_integer();
  else if (kind == "number") ok = j.is_number();
  else if (kind == "boolean") ok = j.is_boolean();
  if (!ok) {
    const std::string article = (kind == "object" || kind == "array" || kind == "integer") ? "an " : "a ";
    Fail("must be " + article + std::string(kind) + ", got " + JsonTypeName(j));
  }
}

bool JsonView::Has(std::string_view key) const { return j_->is_object() && j_->contains(key); }

JsonView JsonView::Field(std::string_view key, std::string_view kind) const {
  Expect("object");
  const auto it = j_->find(key);
  if (it == j_->end()) {
    throw Error(where_ + ": field " + Name(key) + " is missing (was the file written by this version of gtos?)");
  }
  JsonView v(*it, where_, Name(key));
  if (!kind.empty()) v.Expect(kind);
  return v;
}

JsonView JsonView::At(std::size_t index, std::string_view kind) const {
  Expect("array");
  if (index >= j_->size()) Fail("has " + std::to_string(j_->size()) + " entries, index " + std::to_string(index) + " is missing");
  JsonView v((*j_)[index], where_, Name(index));
  if (!kind.empty()) v.Expect(kind);
  return v;
}

std::size_t JsonView::Size() const {
  if (!j_->is_array() && !j_->is_object()) Fail("must be an array, got " + JsonTypeName(*j_));
  return j_->size();
}

std::string JsonView::String() const {
  Expect("string");
  return j_->get<std::string>();
}

std::int64_t JsonView::Int(std::int64_t lo, std::int64_t hi) const {
  Expect("integer");
  if (j_->is_number_unsigned() && j_->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    Fail("= " + j_->dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  const std::int64_t v = j_->get<std::int64_t>();
  if (v < lo || v > hi) Fail("= " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

double JsonView::Number() const {
  Expect("number");
  const double v = j_->get<double>();
  if (!std::isfinite(v)) Fail("must be finite");
  return v;
}

bool JsonView::Bool() const {
  Expect("boolean");
  return j_->get<bool>();
}

}  // namespace gtos::io
