#include "common/io/npy.h"

#include <bit>
#include <cstring>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"

namespace gtos::io {

static_assert(std::endian::native == std::endian::little, "the .npy writer assumes a little-endian host");

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;
constexpr std::size_t kAlign = 64;

std::string DictText(NpyDtype dtype, std::size_t rows, std::size_t cols) {
  return std::string("{'descr': '") + NpyDescr(dtype) + "', 'fortran_order': False, 'shape': (" +
         std::to_string(rows) + ", " + std::to_string(cols) + "), }";
}

template <class T>
std::string Encode(NpyDtype dtype, std::span<const T> data, std::size_t rows, std::size_t cols) {
  if (data.size() != rows * cols) {
    throw Error("npy: data has " + std::to_string(data.size()) + " elements but shape is (" + std::to_string(rows) +
                ", " + std::to_string(cols) + "); pass rows * cols elements");
  }
  std::string out = NpyPreamble(dtype, rows, cols);
  const std::size_t head = out.size();
  out.resize(head + data.size_bytes());
  if (!data.empty()) std::memcpy(out.data() + head, data.data(), data.size_bytes());
  return out;
}

std::string WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  WriteFileAtomic(path, bytes);
  return Sha256Hex(bytes);
}

}  // namespace

const char* NpyDescr(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::kFloat32: return "<f4";
    case NpyDtype::kFloat64: return "<f8";
    case NpyDtype::kInt32: return "<i4";
  }
  GTOS_CHECK(false, "unknown NpyDtype");
  return "";
}

std::size_t NpyItemSize(NpyDtype dtype) {
  switch (dtype) {
    case NpyDtype::kFloat32: return 4;
    case NpyDtype::kFloat64: return 8;
    case NpyDtype::kInt32: return 4;
  }
  GTOS_CHECK(false, "unknown NpyDtype");
  return 0;
}

std::string NpyPreamble(NpyDtype dtype, std::size_t rows, std::size_t cols) {
  std::string dict = DictText(dtype, rows, cols);
  // magic (6) + version (2) + length (2) + dict + padding + '\n' ≡ 0 (mod 64).
  const std::size_t unpadded = kMagicLen + 2 + 2 + dict.size() + 1;
  const std::size_t pad = (kAlign - unpadded % kAlign) % kAlign;
  const std::size_t header_len = dict.size() + pad + 1;
  GTOS_CHECK(header_len <= 0xFFFF, "npy header too long for format 1.0");
  std::string out(kMagic, kMagicLen);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(header_len & 0xFF));
  out.push_back(static_cast<char>((header_len >> 8) & 0xFF));
  out += dict;
  out.append(pad, ' ');
  out.push_back('\n');
  return out;
}

std::string EncodeNpy(std::span<const float> d, std::size_t r, std::size_t c) { return Encode(NpyDtype::kFloat32, d, r, c); }
std::string EncodeNpy(std::span<const double> d, std::size_t r, std::size_t c) { return Encode(NpyDtype::kFloat64, d, r, c); }
std::string EncodeNpy(std::span<const std::int32_t> d, std::size_t r, std::size_t c) {
  return Encode(NpyDtype::kInt32, d, r, c);
}

std::string WriteNpy(const std::filesystem::path& p, std::span<const float> d, std::size_t r, std::size_t c) {
  return WriteBytes(p, EncodeNpy(d, r, c));
}
std::string WriteNpy(const std::filesystem::path& p, std::span<const double> d, std::size_t r, std::size_t c) {
  return WriteBytes(p, EncodeNpy(d, r, c));
}
std::string WriteNpy(const std::filesystem::path& p, std::span<const std::int32_t> d, std::size_t r, std::size_t c) {
  return WriteBytes(p, EncodeNpy(d, r, c));
}

NpyArray ReadNpy(const std::filesystem::path& path) {
  const std::string bytes = ReadFileText(path);
  auto bad = [&](const std::string& why) {
    return Error(path.string() + ": not a .npy file this reader accepts (" + why +
                 "); write it with gtos::io::WriteNpy");
  };
  if (bytes.size() < 10 || bytes.compare(0, kMagicLen, kMagic, kMagicLen) != 0) throw bad("bad magic");
  if (bytes[6] != '\x01' || bytes[7] != '\x00') throw bad("version is not 1.0");
  const std::size_t header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  if (bytes.size() < 10 + header_len) throw bad("truncated header");
  const std::string header = bytes.substr(10, header_len);
  NpyArray a;
  bool found = false;
  for (NpyDtype dt : {NpyDtype::kFloat32, NpyDtype::kFloat64, NpyDtype::kInt32}) {
    if (header.find(std::string("'descr': '") + NpyDescr(dt) + "'") != std::string::npos) {
      a.dtype = dt;
      found = true;
    }
  }
  if (!found) throw bad("dtype is not <f4, <f8 or <i4");
  if (header.find("'fortran_order': False") == std::string::npos) throw bad("not C order");
  const std::size_t s = header.find("'shape': (");
  if (s == std::string::npos) throw bad("no shape");
  unsigned long long r = 0, c = 0;
  if (std::sscanf(header.c_str() + s, "'shape': (%llu, %llu)", &r, &c) != 2) throw bad("shape is not 2-D");
  a.rows = r;
  a.cols = c;
  // The shape is checked against the bytes that are there without multiplying first (a shape
  // whose product overflows would otherwise wrap to a size that matches).
  const std::size_t data_bytes = bytes.size() - 10 - header_len;
  const std::size_t item = NpyItemSize(a.dtype);
  const bool fits = data_bytes % item == 0 && (a.cols == 0 ? data_bytes == 0
                                                           : a.rows <= data_bytes / item / a.cols &&
                                                                 a.rows * a.cols == data_bytes / item);
  if (!fits) throw bad("data size does not match the shape");
  a.data = bytes.substr(10 + header_len);
  return a;
}

}  // namespace gtos::io
