// The stage registry (common/config/stage.h): the stages every role knows, in the pipeline's
// order, with their sections, seed streams and task kinds; and the canonical config it writes.
// Oracle for the canonical form: the SHA-256s of ToYaml of the shipped presets and the golden
// configs as the code before the registry wrote them (commit 0d8f21a, run_config.cc with the
// sections in one file): a run's id and its dataset's config_hash hash these bytes, so the
// registry must not move one of them.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "common/config/run_config.h"
#include "common/config/stage.h"
#include "common/core/error.h"
#include "common/io/sha256.h"
#include "common/stages/enumerate.h"
#include "common/stages/race.h"
#include "common/stages/single.h"
#include "common/stages/synthesize.h"
#include "tests/support/test_paths.h"

namespace gtos::config {
namespace {

TEST(StageRegistryTest, TheStagesInThePipelinesOrder) {
  std::vector<std::string> names;
  for (const Stage& s : Stages()) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"synthesize", "enumerate", "train", "race", "single"}));
  EXPECT_EQ(StageNames(), "synthesize,enumerate,train,race,single");
  ASSERT_NE(FindStage("race"), nullptr);
  EXPECT_EQ(FindStage("race")->name, "race");
  EXPECT_EQ(FindStage("headroom"), nullptr);
  // Every stage has a --help line.
  for (const Stage& s : Stages()) EXPECT_FALSE(s.summary.empty()) << s.name;
}

TEST(StageRegistryTest, SectionsInTheCanonicalOrderTrainLast) {
  EXPECT_EQ(SectionNames(), (std::vector<std::string>{"synthesize", "enumerate", "race", "single", "train"}));
  const RunConfig c;
  ASSERT_EQ(c.sections().size(), 5u);
  const std::string yaml = ToYaml(c);
  std::vector<std::string> tops;
  std::size_t at = 0;
  while (at < yaml.size()) {
    const std::size_t end = yaml.find('\n', at);
    const std::string line = yaml.substr(at, end - at);
    if (!line.empty() && line[0] != ' ' && line[0] != '#') tops.push_back(line);
    at = end == std::string::npos ? yaml.size() : end + 1;
  }
  EXPECT_EQ(tops, (std::vector<std::string>{"run:", "objective:", "synthesize:", "enumerate:", "race:", "single:", "train:"}));
}

TEST(StageRegistryTest, SeedStreamsAreTheStagesOwnAndUnique) {
  EXPECT_EQ(FindStage("synthesize")->seed_stream, 5u);
  EXPECT_EQ(FindStage("enumerate")->seed_stream, 6u);
  EXPECT_EQ(FindStage("train")->seed_stream, 0u);  // train.seed, not a stage stream
  EXPECT_EQ(FindStage("race")->seed_stream, 8u);
  EXPECT_EQ(FindStage("single")->seed_stream, 9u);
  EXPECT_EQ(stages::kSynthesizeSeedStream, 5u);
  EXPECT_EQ(stages::kEnumerateSeedStream, 6u);
  EXPECT_EQ(stages::kRaceSeedStream, 8u);
  EXPECT_EQ(stages::kSingleSeedStream, 9u);
  std::set<std::uint64_t> seen;
  for (const Stage& s : Stages()) {
    if (s.seed_stream != 0) EXPECT_TRUE(seen.insert(s.seed_stream).second) << s.name;
  }
}

TEST(StageRegistryTest, TaskKindsWithTheirRoles) {
  std::vector<std::string> kinds;
  for (const Stage& s : Stages()) {
    for (const StageKind& k : s.kinds) kinds.push_back(s.name + ":" + k.kind + ":" + k.role);
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"synthesize:synthesize.eval:worker", "enumerate:enumerate.subtree:worker",
                                             "train:train:trainer", "race:race.h2h:worker",
                                             "single:single.trials:worker", "single:single.ppo:trainer"}));
  EXPECT_EQ(StageOfKind("single.ppo"), FindStage("single"));
  EXPECT_EQ(StageOfKind("nope"), nullptr);
}

TEST(StageRegistryTest, SectionsByTypeCopyAndCompare) {
  RunConfig a;
  a.Get<stages::RaceSection>().lines = 3;
  a.Get<TrainConfig>().epochs = 7;
  const RunConfig b = a;  // a deep copy
  EXPECT_EQ(b.Get<stages::RaceSection>().lines, 3);
  EXPECT_TRUE(a == b);
  a.Get<stages::RaceSection>().lines = 4;
  EXPECT_EQ(b.Get<stages::RaceSection>().lines, 3);
  EXPECT_FALSE(a == b);
  RunConfig c;
  c = b;
  EXPECT_TRUE(c == b);
  EXPECT_EQ(ParseConfig(ToYaml(c), "round trip"), c);
  struct NotASection {
    bool operator==(const NotASection&) const = default;
  };
  EXPECT_THROW(c.Get<NotASection>(), Error);
}

TEST(StageRegistryTest, ValidateChecksTheTrainSectionToo) {
  RunConfig c;
  c.Validate("cfg");
  c.Get<TrainConfig>().lr = -1.0;
  try {
    c.Validate("cfg");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cfg: train.lr"), std::string::npos) << e.what();
  }
}

TEST(StageRegistryTest, CanonicalYamlIsTheBytesOfTheCodeBeforeTheRegistry) {
  const auto root = testing::TracksDir().parent_path().parent_path();
  const std::pair<const char*, const char*> recorded[] = {
      {"deploy/presets/medium.yaml", "41ff0930e0c8ca238cee957e403ba2d393f1b052b741301ad2653fe8a682a338"},
      {"deploy/presets/paper.yaml", "113f89838f2d40ab010a93f76ac65d86a85c8e7d6a522f88a74bebf51a400ba7"},
      {"deploy/presets/quick.yaml", "816e50b9f0efded5ab23d82647364c0d1c314a0ee194fb498c32230d7574aaf2"},
      {"tests/golden/tiny.yaml", "c6b9c88049507037a341bc74f188a0144663c56a3e03c7dab9bd505031a1a9a4"},
      {"tests/golden/tiny_raw.yaml", "d0bb1ff7f7e5aae9a065438b42ad78865108197f615b3397ebaf9c95531abae2"},
  };
  for (const auto& [file, sha] : recorded) EXPECT_EQ(ConfigHash(LoadConfig(root / file)), sha) << file;
  EXPECT_EQ(ConfigHash(RunConfig{}), "d852f1009bf126af667d3e9e6a45f7c0801d6ffa32d4aa05a40629441b5d571b");
}

}  // namespace
}  // namespace gtos::config
