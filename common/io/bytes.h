// Exact binary encoding of plain records for the wire (task payloads and results) and the binary
// files (the model file, the policy file): fixed-width little-endian integers and IEEE-754
// doubles by their bit pattern, so a decoded value is bitwise the encoded one on every host. The
// one reader of them checks every length against what is left and throws
// gtos::Error("<what>: truncated …") instead of reading past the end.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "common/core/error.h"

namespace gtos::io {

static_assert(std::endian::native == std::endian::little, "the wire format assumes a little-endian host");

class ByteWriter {
 public:
  template <class T>
    requires std::is_arithmetic_v<T>
  void Put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  void PutString(std::string_view s) {
    Put<std::uint64_t>(s.size());
    out_.append(s);
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  void PutVector(const std::vector<T>& v) {
    Put<std::uint64_t>(v.size());
    for (const T& x : v) Put<T>(x);
  }
  const std::string& bytes() const { return out_; }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string what) : in_(bytes), what_(std::move(what)) {}
  // A reader of a file's fields: a read past the end throws "<where>: truncated <kind> (<size>
  // bytes, ends inside the <field>); <fix>" (e.g. "model file", "write it again with gtos-trainer").
  static ByteReader ForFile(std::string_view bytes, std::string where, std::string kind, std::string fix) {
    ByteReader r(bytes, std::move(where));
    r.file_kind_ = std::move(kind);
    r.fix_ = std::move(fix);
    return r;
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  T Get(const char* field = nullptr) {
    Need(sizeof(T), field);
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // The next n bytes as they are.
  std::string_view Take(std::size_t n, const char* field = nullptr) {
    Need(n, field);
    const std::string_view s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  // n values into out (their bytes as they are: the host's layout, little-endian).
  template <class T>
    requires std::is_arithmetic_v<T>
  void GetArray(T* out, std::size_t n, const char* field = nullptr) {
    if (n > (in_.size() - pos_) / sizeof(T)) Need(n * sizeof(T), field);
    std::memcpy(out, in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::size_t pos() const { return pos_; }
  std::string GetString() {
    const std::uint64_t n = Get<std::uint64_t>();
    Need(n);
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  std::vector<T> GetVector() {
    const std::uint64_t n = Get<std::uint64_t>();
    if (n > (in_.size() - pos_) / sizeof(T)) Fail("a vector of " + std::to_string(n) + " elements");
    std::vector<T> v(n);
    for (auto& x : v) x = Get<T>();
    return v;
  }
  // Throws unless every byte was consumed (trailing garbage is corruption too).
  void ExpectEnd() const {
    if (pos_ != in_.size()) throw Error(what_ + ": " + std::to_string(in_.size() - pos_) + " unexpected trailing bytes");
  }

 private:
  void Need(std::uint64_t n, const char* field = nullptr) const {
    if (n <= in_.size() - pos_) return;
    if (!file_kind_.empty()) {
      throw Error(what_ + ": truncated " + file_kind_ + " (" + std::to_string(in_.size()) + " bytes, ends inside the " +
                  (field != nullptr ? field : "data") + "); " + fix_);
    }
    Fail(std::to_string(n) + " more bytes");
  }
  [[noreturn]] void Fail(const std::string& wanted) const {
    throw Error(what_ + ": truncated (wanted " + wanted + " at byte " + std::to_string(pos_) + " of " +
                std::to_string(in_.size()) + ")");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  std::string what_;
  std::string file_kind_, fix_;  // ForFile
};

}  // namespace gtos::io
