// Strict JSON reading (common/io/json_file.h) and the run directory's hash manifest
// (common/io/hash_manifest.h).
#include <gtest/gtest.h>

#include <fstream>

#include "common/core/error.h"
#include "common/io/hash_manifest.h"
#include "common/io/json_file.h"
#include "common/io/sha256.h"
#include "tests/support/test_paths.h"

namespace gtos::io {
namespace {

namespace fs = std::filesystem;

template <class F>
std::string ErrorOf(F fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(JsonFileTest, DuplicateKeysAndDeepNestingAreRefused) {
  EXPECT_EQ(ErrorOf([] { ParseJsonStrict(R"({"a": 1, "b": {"c": 1, "c": 2}})", "s.json"); }),
            "s.json: key \"c\" appears twice in one object; keep one");
  EXPECT_EQ(ErrorOf([] { ParseJsonStrict(R"({"a": {"c": 1}, "b": {"c": 2}})", "s.json"); }), "");
  EXPECT_EQ(ErrorOf([] { ParseJsonStrict(std::string(100, '[') + std::string(100, ']'), "s.json"); }),
            "s.json: JSON nested deeper than 64 levels");
  EXPECT_NE(ErrorOf([] { ParseJsonStrict("{\"a\": ", "s.json"); }).find("s.json: not valid JSON ("), std::string::npos);
}

TEST(JsonFileTest, WrongTypesNameTheFileAndTheField) {
  const nlohmann::json j = ParseJsonStrict(R"({"files": {"x": {"shape": ["many", 3], "sha256": 5}}, "n": 1.5})", "d.json");
  const JsonView v(j, "d.json");
  const JsonView x = v.Field("files", "object").Field("x", "object");
  EXPECT_EQ(ErrorOf([&] { x.Field("shape", "array").At(0, "integer"); }),
            "d.json: files.x.shape[0] must be an integer, got a string");
  EXPECT_EQ(ErrorOf([&] { x.String("sha256"); }), "d.json: files.x.sha256 must be a string, got an integer");
  EXPECT_EQ(ErrorOf([&] { x.String("file"); }),
            "d.json: field files.x.file is missing (was the file written by this version of gtos?)");
  EXPECT_EQ(x.Field("shape", "array").At(1, "integer").Int(0, 10), 3);
  EXPECT_EQ(ErrorOf([&] { x.Field("shape", "array").At(1, "integer").Int(0, 2); }), "d.json: files.x.shape[1] = 3 is outside [0, 2]");
  EXPECT_EQ(ErrorOf([&] { x.Field("shape", "array").At(5); }), "d.json: files.x.shape has 2 entries, index 5 is missing");
  EXPECT_EQ(ErrorOf([&] { v.Field("n", "object"); }), "d.json: n must be an object, got a number");
}

TEST(HashManifestTest, RecordsVerifiesAndNamesTheChange) {
  const fs::path dir = testing::MakeTempDir("manifest");
  std::ofstream(dir / "population.csv") << "id\n0\n";
  EXPECT_NE(ErrorOf([&] { VerifyFileHash(dir, "population.csv", "rerun it"); }).find("no SHA-256 recorded for it"),
            std::string::npos);
  RecordFileHash(dir, "population.csv");
  EXPECT_NO_THROW(VerifyFileHash(dir, "population.csv", "rerun it"));
  std::ofstream(dir / "other.csv") << "x\n";
  RecordFileHash(dir, "other.csv");
  RecordFileHash(dir, "population.csv");  // replaced, not appended
  std::ifstream in(dir / kHashManifest);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, Sha256File(dir / "other.csv") + "  other.csv\n" + Sha256File(dir / "population.csv") + "  population.csv\n");
  std::ofstream(dir / "population.csv", std::ios::app) << "1\n";
  const std::string e = ErrorOf([&] { VerifyFileHash(dir, "population.csv", "rerun it"); });
  EXPECT_NE(e.find("population.csv: SHA-256 "), std::string::npos) << e;
  EXPECT_NE(e.find("(the file was changed after it was written); rerun it"), std::string::npos) << e;
  std::ofstream(dir / kHashManifest, std::ios::app) << "junk\n";
  EXPECT_NE(ErrorOf([&] { VerifyFileHash(dir, "other.csv", "x"); }).find("hashes.sha256:3: not a '<sha256>  <file>' line"),
            std::string::npos);
}

TEST(HashManifestTest, ShaFileOfConfig) {
  const fs::path dir = testing::MakeTempDir("shafile");
  std::ofstream(dir / "config.yaml") << "run: {seed: 1}\n";
  std::ofstream(dir / "config.sha256") << Sha256File(dir / "config.yaml") << "  config.yaml\n";
  EXPECT_NO_THROW(VerifyAgainstSha256File(dir / "config.yaml", dir / "config.sha256", "fix"));
  std::ofstream(dir / "config.yaml", std::ios::app) << "# edit\n";
  EXPECT_NE(ErrorOf([&] { VerifyAgainstSha256File(dir / "config.yaml", dir / "config.sha256", "fix"); }).find("; fix"),
            std::string::npos);
}

}  // namespace
}  // namespace gtos::io
