// NumPy .npy files (format version 1.0), 2-D C-order arrays of float32, float64 or int32,
// little endian, so that `numpy.load(path)` reads them directly.
//
// Byte layout written (NumPy's own writer produces the same header for these dtypes):
//   "\x93NUMPY" 0x01 0x00 <uint16 LE header_len> <header> <data>
//   header = "{'descr': '<f4', 'fortran_order': False, 'shape': (R, C), }" padded with spaces
//            and ended by '\n' so that 10 + header_len is a multiple of 64 (NumPy's alignment);
//   data   = R*C elements, row-major, little endian.
// Files are written through AtomicFileWriter (temp + fsync + rename).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gtos::io {

enum class NpyDtype { kFloat32, kFloat64, kInt32 };

// "<f4", "<f8", "<i4".
const char* NpyDescr(NpyDtype dtype);
std::size_t NpyItemSize(NpyDtype dtype);

// Magic, version, header length and the padded header: everything before the data.
std::string NpyPreamble(NpyDtype dtype, std::size_t rows, std::size_t cols);

// Preamble + data as one byte string. data.size() must equal rows * cols.
std::string EncodeNpy(std::span<const float> data, std::size_t rows, std::size_t cols);
std::string EncodeNpy(std::span<const double> data, std::size_t rows, std::size_t cols);
std::string EncodeNpy(std::span<const std::int32_t> data, std::size_t rows, std::size_t cols);

// Atomic write; returns the SHA-256 (hex) of the file's bytes.
std::string WriteNpy(const std::filesystem::path& path, std::span<const float> data, std::size_t rows,
                     std::size_t cols);
std::string WriteNpy(const std::filesystem::path& path, std::span<const double> data, std::size_t rows,
                     std::size_t cols);
std::string WriteNpy(const std::filesystem::path& path, std::span<const std::int32_t> data, std::size_t rows,
                     std::size_t cols);

// A file read back by ReadNpy: only the subset this writer produces (v1.0, 2-D, C order, the
// three dtypes above) is accepted; anything else is a gtos::Error naming the file.
struct NpyArray {
  NpyDtype dtype = NpyDtype::kFloat32;
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::string data;  // raw little-endian bytes, rows * cols * item size
};
NpyArray ReadNpy(const std::filesystem::path& path);

}  // namespace gtos::io
