// SHA-256 (FIPS 180-4) over OpenSSL's libcrypto EVP interface. Used for dataset and config
// hashes in run directories: the hex digest is lower case, 64 characters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace gtos::io {

// Incremental hasher: Update() any number of times, then HexDigest() once.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::span<const std::byte> bytes);
  void Update(std::string_view text);
  // Finishes the hash; the hasher cannot be updated afterwards.
  std::string HexDigest();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string Sha256Hex(std::string_view bytes);
std::string Sha256Hex(std::span<const std::byte> bytes);
// Hash of a whole file; throws gtos::Error naming the file if it cannot be read.
std::string Sha256File(const std::filesystem::path& path);

}  // namespace gtos::io
