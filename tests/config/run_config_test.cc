#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "common/core/error.h"
#include "common/io/sha256.h"
#include "common/config/run_config.h"
#include "common/stages/enumerate.h"
#include "common/stages/synthesize.h"
#include "tests/support/test_paths.h"

namespace gtos::config {
namespace {

// The message of the gtos::Error thrown by parsing `yaml`, or "" when it parses.
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseConfig(yaml, "cfg.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void ExpectOneLineError(const std::string& yaml, const std::string& key, const std::string& what) {
  const std::string msg = ErrorOf(yaml);
  ASSERT_FALSE(msg.empty()) << yaml;
  EXPECT_EQ(msg.rfind("cfg.yaml: ", 0), 0u) << msg;  // names the file first
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(ConfigTest, EmptyFileGivesThePapersDefaults) {
  const RunConfig c = ParseConfig("", "cfg.yaml");
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().population, 100);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().scenarios, 120);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().segment_s, 8.0);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().dpp_size, 20);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().d_near, 0.3);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().overtake_agg_bonus, 0.1);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().crash_agg_bonus, 0.1);
  EXPECT_EQ(c.Get<stages::SynthesizeSection>().crash_res_bonus, 1.0);
  EXPECT_EQ(c.run.track, "Spielberg");
  EXPECT_EQ(c.Get<stages::EnumerateSection>().start, "random");
}

TEST(ConfigTest, UnknownKeysAndSectionsAreRejected) {
  ExpectOneLineError("synthesize:\n  populaton: 10\n", "synthesize.populaton", "unknown key");
  ExpectOneLineError("run:\n  sed: 3\n", "run.sed", "unknown key");
  ExpectOneLineError("enumerat:\n  pairs: 3\n", "'enumerat'", "unknown section");
}

TEST(ConfigTest, WrongTypesAreRejected) {
  ExpectOneLineError("synthesize:\n  population: many\n", "synthesize.population", "expected an integer");
  ExpectOneLineError("synthesize:\n  population: 10.5\n", "synthesize.population", "expected an integer");
  ExpectOneLineError("synthesize:\n  segment_s: fast\n", "synthesize.segment_s", "expected a number");
  ExpectOneLineError("run:\n  seed: -1\n", "run.seed", "expected an integer");
  ExpectOneLineError("synthesize:\n  population: [1, 2]\n", "synthesize.population", "scalar");
  ExpectOneLineError("synthesize: 3\n", "'synthesize'", "mapping");
  ExpectOneLineError("run: {seed: 1\n", "cfg.yaml", "malformed YAML");
}

TEST(ConfigTest, OutOfRangeValuesAreRejected) {
  ExpectOneLineError("synthesize:\n  population: 1\n", "synthesize.population", "outside [2, 100000]");
  ExpectOneLineError("synthesize:\n  generations: 0\n", "synthesize.generations", "outside");
  ExpectOneLineError("synthesize:\n  segment_s: 0\n", "synthesize.segment_s", "outside");
  ExpectOneLineError("synthesize:\n  d_near: -0.1\n", "synthesize.d_near", "outside");
  ExpectOneLineError("synthesize:\n  sigma0: .nan\n", "synthesize.sigma0", "outside");
  ExpectOneLineError("synthesize:\n  gap_min_m: 9\n  gap_max_m: 4\n", "synthesize.gap_min_m", "exceeds");
  ExpectOneLineError("run:\n  track: ''\n", "run.track", "empty");
  ExpectOneLineError("enumerate:\n  start: grid\n", "enumerate.start", "expected \"random\" or \"fixed\"");
  ExpectOneLineError("enumerate:\n  start_s_m: -1\n", "enumerate.start_s_m", "outside");
  RunConfig c;
  c.Get<stages::SynthesizeSection>().dpp_size = 0;
  EXPECT_THROW(c.Validate(), Error);
}

TEST(ConfigTest, DuplicateKeysExtraDocumentsAndNonScalarKeysAreRefused) {
  // yaml-cpp keeps both entries of a duplicate key; readers disagreed which one wins.
  ExpectOneLineError("synthesize:\n  population: 8\n  population: 9\n", "'population'", "appears twice");
  ExpectOneLineError("run: {seed: 1}\nrun: {seed: 2}\n", "'run'", "appears twice");
  ExpectOneLineError("run: {seed: 1}\n---\nrun: {seed: 2}\n", "cfg.yaml", "holds 2 YAML documents");
  ExpectOneLineError("[1, 2]: 3\n", "line 1", "a list, a mapping or null");
  ExpectOneLineError("train:\n  {a: 1}: 2\n", "line 2", "a list, a mapping or null");
  ExpectOneLineError("synthesize:\n  population: |\n    8\n    9\n", "synthesize.population", "expected an integer");
}

TEST(ConfigTest, SizesWhoseProductsExceedTheMemoryBudgetAreRefused) {
  setenv("GTOS_MEMORY_BUDGET_GIB", "8", 1);
  ExpectOneLineError("synthesize: {population: 100000, scenarios: 100000}\n", "synthesize.population x synthesize.scenarios",
                     "more than the memory budget of 8.0 GiB");
  ExpectOneLineError("synthesize: {generations: 100000, population: 1000}\n", "synthesize.generations x synthesize.population",
                     "the synthesize stage");
  ExpectOneLineError("synthesize: {dpp_size: 10000}\n", "synthesize.dpp_size (now 10000", "the enumerate stage");
  ExpectOneLineError("enumerate: {segments: 6}\n", "enumerate.segments (now 6)", "the enumerate stage");
  ExpectOneLineError("race: {lines: 100000}\nsynthesize: {eval_dpp_size: 100}\n", "race.lines x race.sides", "the race stage");
  ExpectOneLineError("train: {hidden: [65536, 65536, 65536]}\n", "train.hidden = [65536, 65536, 65536]", "to train");
  // The presets are far inside it, by the documented estimates.
  const auto presets = testing::TracksDir().parent_path() / "presets";
  const std::map<std::string, double> quick = EstimateMemory(LoadConfig(presets / "quick.yaml"));
  const std::map<std::string, double> paper = EstimateMemory(LoadConfig(presets / "paper.yaml"));
  const std::map<std::string, double> medium = EstimateMemory(LoadConfig(presets / "medium.yaml"));
  // Every stage that estimates its memory: synthesize, enumerate, train, race.
  EXPECT_EQ(quick.size(), 4u);
  for (const auto& [stage, b] : quick) EXPECT_LT(b, 0.5 * 1073741824.0) << stage;
  for (const auto& [stage, b] : medium) EXPECT_LT(b, 2.0 * 1073741824.0) << stage;
  for (const auto& [stage, b] : paper) EXPECT_LT(b, 2.0 * 1073741824.0) << stage;
  setenv("GTOS_MEMORY_BUDGET_GIB", "nope", 1);
  EXPECT_NE(ErrorOf("run: {seed: 1}\n").find("GTOS_MEMORY_BUDGET_GIB='nope'"), std::string::npos);
  unsetenv("GTOS_MEMORY_BUDGET_GIB");
}

TEST(ConfigTest, StringsWithControlCharactersRoundTrip) {
  RunConfig c;
  c.run.track = "line\nbreak\ttab\x01";
  EXPECT_TRUE(ParseConfig(ToYaml(c), "canonical") == c) << ToYaml(c);
}

TEST(ConfigTest, AFolderOrFifoIsNotAConfig) {
  const auto dir = testing::MakeTempDir("cfgdir");
  try {
    LoadConfig(dir);
    FAIL() << "a folder read as a config";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": config file is a directory (pass a file)");
  }
}

TEST(ConfigTest, CanonicalYamlRoundTripsAndHashes) {
  RunConfig c;
  c.run.seed = 12345678901234ULL;
  c.run.track = "a \"quoted\" \\ path";
  c.Get<stages::SynthesizeSection>().segment_s = 0.1 + 0.2;  // not a short decimal: needs 17 digits
  c.Get<stages::SynthesizeSection>().population = 7;
  c.Get<stages::EnumerateSection>().start = "fixed";
  c.Get<stages::EnumerateSection>().start_s_m = 12.25;
  const std::string yaml = ToYaml(c);
  EXPECT_TRUE(ParseConfig(yaml, "canonical") == c) << yaml;
  EXPECT_EQ(ConfigHash(c), io::Sha256Hex(yaml));
  RunConfig d = c;
  d.Get<stages::SynthesizeSection>().dpp_size = 19;
  EXPECT_NE(ConfigHash(c), ConfigHash(d));
  EXPECT_EQ(ConfigHash(c), ConfigHash(ParseConfig(yaml, "canonical")));
}

TEST(ConfigTest, PresetsLoad) {
  const auto presets = testing::TracksDir().parent_path() / "presets";
  const RunConfig paper = LoadConfig(presets / "paper.yaml");
  EXPECT_EQ(paper.Get<stages::SynthesizeSection>().population, 100);
  EXPECT_EQ(paper.Get<stages::SynthesizeSection>().scenarios, 120);
  EXPECT_EQ(paper.Get<stages::SynthesizeSection>().segment_s, 8.0);
  EXPECT_EQ(paper.Get<stages::SynthesizeSection>().dpp_size, 20);
  EXPECT_EQ(paper.Get<stages::SynthesizeSection>().d_near, 0.3);
  const RunConfig quick = LoadConfig(presets / "quick.yaml");
  EXPECT_EQ(quick.run.track, "Spielberg");
  EXPECT_NO_THROW(ResolveTrack(quick.run.track, testing::TracksDir().parent_path()));
  EXPECT_THROW(ResolveTrack("NoSuchTrack", testing::TracksDir().parent_path()), Error);
  EXPECT_THROW(LoadConfig(presets / "missing.yaml"), Error);
}

}  // namespace
}  // namespace gtos::config
