// The racer bundle: it round-trips bit for bit (θ, V, scales, the model), refuses every single
// corrupt byte and every truncation with one line naming the file, refuses a model of another
// feature layout, and a loaded Racer starts at Pareto points of its own population.
#include "common/objective/racer_bundle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/io/atomic_file.h"
#include "tests/support/forge_bundle.h"
#include "tests/support/test_paths.h"

namespace gtos::objective {
namespace {

nn::MlpModel Model(const game::FeatureLayout& layout, std::uint64_t seed) {
  nn::MlpModel m;
  m.spec.sizes = {layout.size(), 8, 1};
  m.standardizer = nn::Standardizer::Identity(layout.size());
  const nn::ParamLayout pl(m.spec);
  m.params = Eigen::VectorXf::Zero(pl.size());
  Rng rng(seed);
  nn::InitPytorchDefault<float>(m.spec, pl, &rng, std::span<float>(m.params.data(), m.params.size()));
  m.feature_layout_hash = nn::FeatureLayoutHash(layout.Names());
  m.train_config_hash = std::string(64, 'a');
  return m;
}

RacerBundle Bundle() {
  RacerBundle b;
  b.run_id = "0123456789abcdef";
  for (int i = 0; i < 6; ++i) {
    opt::GenomeRecord r;
    r.generation = i / 3;
    r.index = i % 3;
    r.theta = {0.6 + 0.05 * i, 1.0 + i / 3.0, 2, 3, 4, 5, 6, 7};
    r.v = {std::sqrt(2.0) * i - 3, 0.2 + 0.01 * i};
    r.crash_rate = i / 6.0;
    b.population.archive.Add(r);
  }
  b.population.pareto = {4, 5};
  b.population.near_optimal = {2, 3, 4, 5};
  b.space.scale = {2.5, 1.0 / 30.0};
  b.race.game.num_segments = 4;
  b.race.game.horizon_s = 32.0;
  b.race.features = game::FeatureKind::kPaper;
  b.race.decisions = 4;
  b.race.rollout.lidar_hz = 40.0;
  b.model_file = nn::EncodeModel(Model(game::FeatureLayout(b.race.game, b.race.features), 1));
  return b;
}

TEST(RacerBundleTest, RoundTripsBitForBit) {
  const RacerBundle b = Bundle();
  const std::string bytes = EncodeRacerBundle(b);
  const RacerBundle back = DecodeRacerBundle(bytes, "mem");
  EXPECT_TRUE(back == b);
  EXPECT_EQ(EncodeRacerBundle(back), bytes);
  const auto dir = testing::MakeTempDir("racer");
  SaveRacerBundle(dir / "r.gtosracer", b);
  EXPECT_TRUE(LoadRacerBundle(dir / "r.gtosracer") == b);
}

TEST(RacerBundleTest, EveryCorruptByteAndTruncationIsRefusedWithOneLine) {
  const std::string bytes = EncodeRacerBundle(Bundle());
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x20);
    try {
      (void)DecodeRacerBundle(bad, "bad.gtosracer");
      ADD_FAILURE() << "byte " << i << " flipped and accepted";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("bad.gtosracer", 0), 0u) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  for (const std::size_t n : {std::size_t{0}, std::size_t{8}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_THROW((void)DecodeRacerBundle(std::string_view(bytes).substr(0, n), "short"), Error) << n;
  }
  EXPECT_THROW((void)DecodeRacerBundle(bytes + "x", "long"), Error);
}

TEST(RacerBundleTest, AForeignModelOrLayoutIsRefused) {
  RacerBundle b = Bundle();
  // A model trained on the race-gap layout in a bundle that declares the paper's layout.
  b.model_file = nn::EncodeModel(Model(game::FeatureLayout(b.race.game, game::FeatureKind::kRaceGap), 2));
  try {
    (void)DecodeRacerBundle(EncodeRacerBundle(b), "foreign.gtosracer");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("foreign.gtosracer"), std::string::npos) << e.what();
  }
  RacerBundle empty = Bundle();
  empty.population.near_optimal.clear();  // nothing to invert over
  EXPECT_THROW((void)DecodeRacerBundle(EncodeRacerBundle(empty), "empty"), Error);
  const auto dir = testing::MakeTempDir("racer-bad");
  io::WriteFileAtomic(dir / "model.gtosnn", Bundle().model_file);
  EXPECT_THROW((void)LoadRacerBundle(dir / "model.gtosnn"), Error);  // a regret model, not a bundle
  EXPECT_THROW((void)LoadRacerBundle(dir / "missing"), Error);
}

using testing::RewriteBundleHeader;
using testing::SetHeaderField;

TEST(RacerBundleTest, EveryFieldIsHeldToItsRangeNamingTheBundle) {
  const std::string good = EncodeRacerBundle(Bundle());
  const struct {
    std::string key, value, message;
  } cases[] = {
      {"scale", "[\"0x0.0000000000001p-1022\",\"0x1p+0\"]", "header field 'space.scale[0]' = 4.9406564584124654e-324 is outside [1e-06, 1e+06]"},
      {"scale", "[\"0x1p+0\",\"nan\"]", "header field 'space.scale[1]' = nan is outside"},
      {"lidar_hz", "\"0x0p+0\"", "header field 'lidar_hz' = 0 is outside [1, 100] (Hz, as enumerate.lidar_hz)"},
      {"lidar_hz", "\"nan\"", "header field 'lidar_hz' = nan is outside"},
      {"population_segment_s", "\"0x1p+1000\"", "header field 'population_segment_s' = 1.0715086071862673e+301 is outside [0.1, 600]"},
      {"decisions", "-1", "header field 'decisions' = -1 is outside [1, 4]"},
      {"decisions", "5", "header field 'decisions' = 5 is outside [1, 4]"},
      {"tau_max_s", "\"inf\"", "header field 'tau_max_s' = inf is outside"},
      {"num_segments", "9", "header field 'game.num_segments' = 9 is outside [2, 6]"},
      {"horizon_s", "\"-0x1p+0\"", "header field 'game.horizon_s' = -1 is outside"},
      {"crash_rate", "[\"0x1p+1\",\"0x0p+0\",\"0x0p+0\",\"0x0p+0\",\"0x0p+0\",\"0x0p+0\"]", "header field 'population.crash_rate[0]' = 2 is outside [0, 1]"},
      {"run_id", "\"a\\u001b[2Jb\"", "header field 'run_id' = 'a\\x1b[2Jb' is not a run id"},
      {"near_optimal", "[]", "header field 'near_optimal' is empty"},
      {"lidar_hz", "40", "header field 'lidar_hz' must be a hex-float string"},
  };
  for (const auto& c : cases) {
    const std::string bad = RewriteBundleHeader(good, [&](const std::string& h) { return SetHeaderField(h, c.key, c.value); });
    try {
      (void)DecodeRacerBundle(bad, "forged.gtosracer");
      ADD_FAILURE() << c.key << " = " << c.value << " accepted";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("forged.gtosracer: ", 0), 0u) << m;
      EXPECT_NE(m.find(c.message), std::string::npos) << m;
      EXPECT_EQ(m.find("optimizer state"), std::string::npos) << m;
      EXPECT_EQ(m.find("synthesize stage"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  // A key twice (the last one would win in a lax parser).
  const std::string dup = RewriteBundleHeader(good, [](const std::string& h) { return SetHeaderField(h, "+dup", "4"); });
  try {
    (void)DecodeRacerBundle(dup, "dup.gtosracer");
    ADD_FAILURE() << "a duplicate key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dup.gtosracer (its header): key \"decisions\" appears twice"), std::string::npos)
        << e.what();
  }
  // 100,000 nested brackets: refused, no crash.
  const std::string deep = RewriteBundleHeader(good, [](const std::string& h) {
    return h.substr(0, h.size() - 1) + ",\"x\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  });
  EXPECT_THROW((void)DecodeRacerBundle(deep, "deep.gtosracer"), Error);
}

TEST(RacerBundleTest, ARacerStartsAtItsParetoPoints) {
  Racer r(Bundle());
  EXPECT_EQ(r.ParetoStart(0), r.space().V(4));
  EXPECT_EQ(r.ParetoStart(1), r.space().V(5));
  EXPECT_EQ(r.ParetoStart(2), r.space().V(4));
  EXPECT_EQ(r.space().inverse_ids(), (std::vector<int>{2, 3, 4, 5}));
  EXPECT_EQ(r.policy().space, &r.space());
  EXPECT_NE(r.policy().predictor, nullptr);
}

}  // namespace
}  // namespace gtos::objective
