#include "common/io/sha256.h"

#include <openssl/evp.h>

#include <array>
#include <fstream>

#include "common/core/error.h"

namespace gtos::io {

struct Sha256::Impl {
  EVP_MD_CTX* ctx = nullptr;
  bool finished = false;
};

Sha256::Sha256() : impl_(std::make_unique<Impl>()) {
  impl_->ctx = EVP_MD_CTX_new();
  GTOS_CHECK(impl_->ctx != nullptr, "EVP_MD_CTX_new failed");
  GTOS_CHECK(EVP_DigestInit_ex(impl_->ctx, EVP_sha256(), nullptr) == 1, "EVP_DigestInit_ex failed");
}

Sha256::~Sha256() { EVP_MD_CTX_free(impl_->ctx); }

void Sha256::Update(std::span<const std::byte> bytes) {
  GTOS_CHECK(!impl_->finished, "Sha256::Update after HexDigest");
  if (bytes.empty()) return;
  GTOS_CHECK(EVP_DigestUpdate(impl_->ctx, bytes.data(), bytes.size()) == 1, "EVP_DigestUpdate failed");
}

void Sha256::Update(std::string_view text) { Update(std::as_bytes(std::span(text.data(), text.size()))); }

std::string Sha256::HexDigest() {
  GTOS_CHECK(!impl_->finished, "Sha256::HexDigest called twice");
  impl_->finished = true;
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int len = 0;
  GTOS_CHECK(EVP_DigestFinal_ex(impl_->ctx, md.data(), &len) == 1 && len == 32, "EVP_DigestFinal_ex failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(64, '0');
  for (unsigned int i = 0; i < len; ++i) {
    out[2 * i] = kHex[md[i] >> 4];
    out[2 * i + 1] = kHex[md[i] & 0xF];
  }
  return out;
}

std::string Sha256Hex(std::string_view bytes) {
  Sha256 h;
  h.Update(bytes);
  return h.HexDigest();
}

std::string Sha256Hex(std::span<const std::byte> bytes) {
  Sha256 h;
  h.Update(bytes);
  return h.HexDigest();
}

std::string Sha256File(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open for hashing; check that the file exists and is readable");
  Sha256 h;
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize n = in.gcount();
    if (n > 0) h.Update(std::string_view(buf.data(), static_cast<std::size_t>(n)));
  }
  if (in.bad()) throw Error(path.string() + ": read error while hashing; check the disk");
  return h.HexDigest();
}

}  // namespace gtos::io
