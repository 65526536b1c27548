#include "common/io/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/core/csv.h"
#include "common/core/error.h"

namespace gtos::io {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("gtos_atomic_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::size_t EntryCount() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesExactBytesAndLeavesNoTemporary) {
  const fs::path p = dir_ / "a.bin";
  const std::string bytes("x\0y\n\xff", 5);
  WriteFileAtomic(p, bytes);
  EXPECT_EQ(ReadFileText(p), bytes);
  EXPECT_EQ(EntryCount(), 1u);
}

TEST_F(AtomicFileTest, TargetKeepsOldContentUntilCommit) {
  const fs::path p = dir_ / "a.txt";
  WriteFileAtomic(p, "old");
  AtomicFileWriter w(p);
  w.Write("new content");
  EXPECT_EQ(ReadFileText(p), "old");  // a reader meanwhile sees the complete old file
  EXPECT_TRUE(fs::exists(w.temp_path()));
  w.Commit();
  EXPECT_EQ(ReadFileText(p), "new content");
  EXPECT_FALSE(fs::exists(w.temp_path()));
}

TEST_F(AtomicFileTest, AbandonedWriterRemovesTemporaryAndKeepsTarget) {
  const fs::path p = dir_ / "a.txt";
  WriteFileAtomic(p, "old");
  try {
    AtomicFileWriter w(p);
    w.Write("half of the ");
    throw std::runtime_error("crash in the middle");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadFileText(p), "old");
  EXPECT_EQ(EntryCount(), 1u);
  {
    AtomicFileWriter w(dir_ / "never.txt");
    w.Write("x");
  }
  EXPECT_FALSE(fs::exists(dir_ / "never.txt"));
  EXPECT_EQ(EntryCount(), 1u);
}

TEST_F(AtomicFileTest, JsonWithTrailingNewline) {
  const fs::path p = dir_ / "m.json";
  WriteJsonAtomic(p, nlohmann::json{{"b", 1}, {"a", "x"}});
  EXPECT_EQ(ReadFileText(p), "{\n  \"a\": \"x\",\n  \"b\": 1\n}\n");
}

TEST_F(AtomicFileTest, MissingDirectoryIsAnErrorNamingTheFile) {
  try {
    WriteFileAtomic(dir_ / "no" / "such" / "f.txt", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("f.txt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gtos::io
