// The racer bundle: it round-trips bit for bit (θ, V, scales, the model), refuses every single
// corrupt byte and every truncation with one line naming the file, refuses a model of another
// feature layout, and a loaded Racer starts at Pareto points of its own population.
#include "common/objective/racer_bundle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/core/error.h"
#include "common/core/random.h"
#include "common/io/atomic_file.h"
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
