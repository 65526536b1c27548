// Exact binary encoding of plain records for the wire (task payloads and results): fixed-width
// little-endian integers and IEEE-754 doubles by their bit pattern, so a decoded value is
// bitwise the encoded one on every host. The reader checks every length against what is left
// and throws gtos::Error("<what>: truncated …") instead of reading past the end.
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
  template <class T>
    requires std::is_arithmetic_v<T>
  T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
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
  void Need(std::uint64_t n) const {
    if (n > in_.size() - pos_) Fail(std::to_string(n) + " more bytes");
  }
  [[noreturn]] void Fail(const std::string& wanted) const {
    throw Error(what_ + ": truncated (wanted " + wanted + " at byte " + std::to_string(pos_) + " of " +
                std::to_string(in_.size()) + ")");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  std::string what_;
};

}  // namespace gtos::io
