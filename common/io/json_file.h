// Strict reading of the JSON files GTOS reads back (synthesize/state.json, the dataset sidecar,
// model sidecars): a regular file of bounded size, one JSON value, no key twice in an object,
// and typed access whose errors are one gtos::Error line naming the file and the field
// ("<file>: files.features.shape[0] must be an integer, got a string"), never nlohmann's
// type_error escaping as an internal error.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/core/file.h"

namespace gtos::io {

// Parses `text` (duplicate keys refused); `where` names the origin in messages.
nlohmann::json ParseJsonStrict(std::string_view text, const std::string& where);
// ReadRegularFile + ParseJsonStrict.
nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view what,
                            std::size_t max_bytes = kMaxTextFileBytes);

// A field of a JSON object, with the file and the field's path in every message. `path` is the
// object's own path ("" for the root, "files.features"); fields are named path + "." + key.
class JsonView {
 public:
  JsonView(const nlohmann::json& j, std::string where, std::string path = "")
      : j_(&j), where_(std::move(where)), path_(std::move(path)) {}

  const nlohmann::json& json() const { return *j_; }
  const std::string& where() const { return where_; }
  std::string Name(std::string_view key) const { return path_.empty() ? std::string(key) : path_ + "." + std::string(key); }
  std::string Name(std::size_t index) const { return path_ + "[" + std::to_string(index) + "]"; }

  bool Has(std::string_view key) const;
  // The field, which must exist; `kind` the type it must have ("object", "array", "string",
  // "integer", "number", "boolean") or "" for any.
  JsonView Field(std::string_view key, std::string_view kind = "") const;
  JsonView At(std::size_t index, std::string_view kind = "") const;  // element of an array
  std::size_t Size() const;  // of an array or object

  std::string String() const;
  std::int64_t Int(std::int64_t lo, std::int64_t hi) const;
  double Number() const;  // finite
  bool Bool() const;

  // Shorthands: Field(key).String() etc.
  std::string String(std::string_view key) const { return Field(key, "string").String(); }
  std::int64_t Int(std::string_view key, std::int64_t lo, std::int64_t hi) const { return Field(key, "integer").Int(lo, hi); }
  double Number(std::string_view key) const { return Field(key, "number").Number(); }

  [[noreturn]] void Fail(const std::string& what) const;  // "<where>: <path> <what>"

 private:
  void Expect(std::string_view kind) const;
  const nlohmann::json* j_;
  std::string where_, path_;
};

// The type of a JSON value in words ("a string", "an object", ...).
std::string JsonTypeName(const nlohmann::json& j);

}  // namespace gtos::io
