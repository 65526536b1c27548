#include "common/io/npy.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <vector>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"

namespace gtos::io {
namespace {

namespace fs = std::filesystem;

// The NPY 1.0 layout written out by hand: magic, version 1.0, little-endian uint16 header
// length, the dict, spaces, '\n', padded so the data starts at a multiple of 64.
TEST(NpyTest, Float32HeaderBytesExactly) {
  const std::vector<float> d = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
  const std::string b = EncodeNpy(std::span<const float>(d), 3, 2);
  const std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }";  // 59 chars
  // 10 + 59 + 1 = 70 -> next multiple of 64 is 128: 58 spaces, header_len = 118 = 0x76.
  std::string want("\x93NUMPY\x01\x00\x76\x00", 10);
  want += dict + std::string(58, ' ') + "\n";
  ASSERT_EQ(want.size(), 128u);
  ASSERT_EQ(b.size(), 128u + 24u);
  EXPECT_EQ(b.substr(0, 128), want);
  // 1.0f = 0x3F800000, little endian; 6.0f = 0x40C00000.
  EXPECT_EQ(b.substr(128, 4), std::string("\x00\x00\x80\x3f", 4));
  EXPECT_EQ(b.substr(148, 4), std::string("\x00\x00\xc0\x40", 4));
}

TEST(NpyTest, Float64AndInt32Headers) {
  const std::vector<double> d = {-2.0};
  const std::string b = EncodeNpy(std::span<const double>(d), 1, 1);
  std::string want("\x93NUMPY\x01\x00\x76\x00", 10);
  want += "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }" + std::string(58, ' ') + "\n";
  EXPECT_EQ(b.substr(0, 128), want);
  EXPECT_EQ(b.substr(128), std::string("\x00\x00\x00\x00\x00\x00\x00\xc0", 8));  // -2.0

  const std::vector<std::int32_t> i(1000 * 40, -1);
  const std::string c = EncodeNpy(std::span<const std::int32_t>(i), 1000, 40);
  std::string want_i("\x93NUMPY\x01\x00\x76\x00", 10);
  // dict is 63 chars: 10 + 63 + 1 = 74 -> 128: 54 spaces.
  want_i += "{'descr': '<i4', 'fortran_order': False, 'shape': (1000, 40), }" + std::string(54, ' ') + "\n";
  EXPECT_EQ(c.substr(0, 128), want_i);
  EXPECT_EQ(c.size(), 128u + 160000u);
  EXPECT_EQ(c.substr(128, 4), std::string("\xff\xff\xff\xff", 4));
}

TEST(NpyTest, WriteReadBackAndHash) {
  const fs::path p = fs::temp_directory_path() / "gtos_npy_test.npy";
  const std::vector<float> d = {0.5f, -1.25f, 3.0f, 7.0f};
  const std::string sha = WriteNpy(p, std::span<const float>(d), 2, 2);
  const std::string bytes = ReadFileText(p);
  EXPECT_EQ(bytes, EncodeNpy(std::span<const float>(d), 2, 2));
  EXPECT_EQ(sha, Sha256Hex(bytes));
  EXPECT_EQ(bytes.size() % 4, 0u);
  const NpyArray a = ReadNpy(p);
  EXPECT_EQ(a.dtype, NpyDtype::kFloat32);
  EXPECT_EQ(a.rows, 2u);
  EXPECT_EQ(a.cols, 2u);
  ASSERT_EQ(a.data.size(), 16u);
  float back[4];
  std::memcpy(back, a.data.data(), 16);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(back[k], d[k]);
  fs::remove(p);
}

TEST(NpyTest, ShapeMismatchIsAnError) {
  const std::vector<float> d(5);
  EXPECT_THROW(EncodeNpy(std::span<const float>(d), 2, 3), Error);
  const std::vector<float> none;
  EXPECT_EQ(EncodeNpy(std::span<const float>(none), 0, 40).size(), 128u);
}

// A shape whose byte count overflows 64 bits must not wrap to the size of the data that is
// there: rows = 2^62 + 32, cols = 1, float32 -> (2^62 + 32) * 4 = 128 (mod 2^64), exactly the
// 32 floats present.
TEST(NpyTest, OverflowingShapeIsRefused) {
  const std::vector<float> d(32, 1.0f);
  std::string b = EncodeNpy(std::span<const float>(d), 32, 1);
  const std::string from = "(32, 1)", to = "(4611686018427387936, 1)";
  const std::size_t at = b.find(from);
  ASSERT_NE(at, std::string::npos);
  // Keep the header length: take the extra characters out of the padding.
  const std::size_t grow = to.size() - from.size();
  b.replace(at, from.size(), to);
  const std::size_t nl = b.find('\n');
  b.erase(nl - grow, grow);
  const fs::path f = fs::temp_directory_path() / ("gtos_npy_overflow_" + std::to_string(::getpid()) + ".npy");
  WriteFileAtomic(f, b);
  try {
    (void)ReadNpy(f);
    ADD_FAILURE() << "an overflowing shape was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data size does not match the shape"), std::string::npos) << e.what();
  }
  fs::remove(f);
}

}  // namespace
}  // namespace gtos::io
