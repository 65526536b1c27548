// The strict-YAML reader every YAML file goes through (common/core/strict_yaml.h), and the
// regular-file reader under it (common/core/file.h).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <future>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/strict_yaml.h"
#include "tests/support/test_paths.h"

namespace gtos {
namespace {

namespace fs = std::filesystem;

std::string ParseError(const std::string& text) {
  try {
    yaml::Parse(text, "f.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StrictYamlTest, DuplicateKeysAreRefusedWithTheirLine) {
  EXPECT_EQ(ParseError("a: 1\nb: 2\na: 3\n"), "f.yaml: key 'a' appears twice in one mapping at line 3; keep one");
  EXPECT_EQ(ParseError("s: {x: 1, x: 2}\n"), "f.yaml: key 'x' appears twice in one mapping at line 1; keep one");
  // The same key in two different mappings is fine.
  EXPECT_EQ(ParseError("a: {x: 1}\nb: {x: 2}\n"), "");
}

TEST(StrictYamlTest, ExtraDocumentsAndNonScalarKeysAreRefused) {
  EXPECT_EQ(ParseError("a: 1\n---\na: 2\n"), "f.yaml: holds 2 YAML documents (separated by '---'); a GTOS YAML file holds one");
  EXPECT_EQ(ParseError("---\na: 1\n"), "");  // one document with its marker
  EXPECT_NE(ParseError("[1, 2]: 3\n").find("f.yaml: a mapping key at line 1 is a list, a mapping or null"), std::string::npos);
  EXPECT_NE(ParseError("{a: 1}: 3\n").find("is a list, a mapping or null"), std::string::npos);
  EXPECT_NE(ParseError("~: 3\n").find("is a list, a mapping or null"), std::string::npos);
  EXPECT_NE(ParseError("a: [1,\n").find("f.yaml: malformed YAML at line"), std::string::npos);
}

TEST(StrictYamlTest, AliasBombsAndDeepNestingAreRefused) {
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  std::string prev = "a";
  for (const char* l : {"b", "c", "d", "e", "f", "g"}) {
    bomb += std::string(l) + ": &" + l + " [*" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" +
            prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + "]\n";
    prev = l;
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(ParseError(bomb).find("more than 100000 YAML nodes"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_NE(ParseError(std::string(100, '[') + std::string(100, ']')).find("deeper than 64 levels"), std::string::npos);
}

TEST(StrictYamlTest, TypedValuesNameTheKeyAndStayOneLine) {
  const yaml::Document d = yaml::Parse("n: 1.5\ni: 7\nbig: 99999999999\nt: |\n  two\n  lines\nl: [1, 2]\nnan: .nan\n", "f");
  EXPECT_EQ(yaml::Number(d.root["n"], "f: s.n"), 1.5);
  EXPECT_EQ(yaml::Integer(d.root["i"], "f: s.i"), 7);
  auto err = [](auto fn) {
    try {
      fn();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err([&] { yaml::Integer(d.root["n"], "f: s.n"); }), "f: s.n: expected an integer, got '1.5'");
  EXPECT_EQ(err([&] { yaml::Integer(d.root["big"], "f: s.big"); }), "f: s.big: expected an integer, got '99999999999'");
  EXPECT_EQ(err([&] { yaml::Number(d.root["t"], "f: s.t"); }), "f: s.t: expected a number, got 'two\\x0Alines\\x0A'");
  EXPECT_EQ(err([&] { yaml::Number(d.root["l"], "f: s.l"); }), "f: s.l: expected a number, got a list");
  EXPECT_EQ(err([&] { yaml::Number(d.root["nan"], "f: s.nan"); }), "f: s.nan: expected a number, got '.nan'");
  EXPECT_EQ(err([&] { yaml::Number(d.root["missing"], "f: s.m"); }), "f: s.m: expected a number, got nothing");
  EXPECT_EQ(err([&] { yaml::CheckRange(std::nan(""), 0.0, 1.0, "f: s.x"); }), "f: s.x = nan is outside [0, 1]");
  EXPECT_EQ(yaml::IntegerList(d.root["l"], "f: s.l"), (std::vector<int>{1, 2}));
}

TEST(RegularFileTest, FifosDoNotBlockAndFoldersAreNamed) {
  const fs::path dir = testing::MakeTempDir("regular");
  const fs::path fifo = dir / "pipe.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Read on another thread: a blocking open would hang the test, not fail it.
  auto read = std::async(std::launch::async, [&] {
    try {
      ReadRegularFile(fifo, "agent file");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("read");
  });
  ASSERT_EQ(read.wait_for(std::chrono::seconds(10)), std::future_status::ready) << "reading a FIFO blocked";
  EXPECT_EQ(read.get(), fifo.string() + ": agent file is a FIFO, not a regular file (pass a regular file)");
  EXPECT_THROW(yaml::Load(fifo, "agent file"), Error);
  EXPECT_EQ(WhyNotRegularFile(dir), "is a directory (pass a file)");
  EXPECT_EQ(WhyNotRegularFile(dir / "none"), "not found (check the path)");
  EXPECT_EQ(WhyNotRegularFile("/dev/null"), "is a device, not a regular file (pass a regular file)");
  std::ofstream(dir / "big") << std::string(3000, 'x');
  try {
    ReadRegularFile(dir / "big", "config file", 1000);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("config file is 3000 bytes, more than the 1000 bytes this reader accepts"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ReadRegularFile(dir / "big", "x").size(), 3000u);
}

TEST(RegularFileTest, SameFileSeesThroughLinksAndSpellings) {
  const fs::path dir = testing::MakeTempDir("samefile");
  std::ofstream(dir / "a") << "a";
  fs::create_symlink(dir / "a", dir / "link");
  EXPECT_TRUE(SameFile(dir / "a", dir / "link"));
  EXPECT_TRUE(SameFile(dir / "a", dir / "." / "a"));
  EXPECT_FALSE(SameFile(dir / "a", dir / "b"));
  EXPECT_TRUE(SameFile(dir / "new", dir / "." / "new"));  // neither exists: the same path
  EXPECT_THROW(RefuseOutputOntoInput(dir / "link", "--render", dir / "a"), Error);
  EXPECT_NO_THROW(RefuseOutputOntoInput(dir / "out.png", "--render", dir / "a"));
}

TEST(OneLineTest, ControlCharactersAreEscaped) {
  EXPECT_EQ(OneLine("a\nb\r\x1b[0m"), "a\\nb\\r\\x1B[0m");
  EXPECT_EQ(OneLine("plain"), "plain");
}

}  // namespace
}  // namespace gtos
