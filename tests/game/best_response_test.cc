// Known answers from OpenSpiel's tabular_exploitability / best_response tests and
// docs/algorithms.md#best-response-and-nashconv.
#include "common/game/best_response.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "common/game/fixtures.h"

namespace gtos::game {
namespace {

TEST(BestResponseTest, KuhnUniform) {
  const TabularGame g = KuhnPoker();
  const auto u = UniformPolicy(g);
  const NashConvResult r = NashConv(g, u);
  EXPECT_NEAR(r.nash_conv, 11.0 / 12, 1e-12);
  EXPECT_NEAR(r.exploitability, 0.4583333333333335, 1e-12);
  EXPECT_NEAR(r.br_value[0], 0.5, 1e-12);
  EXPECT_NEAR(r.br_value[1], 0.416666666667, 1e-11);
  EXPECT_NEAR(r.ev0, 0.125, 1e-12);
}

TEST(BestResponseTest, KuhnUniformBestResponseActions) {
  const TabularGame g = KuhnPoker();
  const auto u = UniformPolicy(g);
  // OpenSpiel GetKuhnUniformBestResponsePid0/1 (0 = pass, 1 = bet; ties to the lowest action).
  const std::map<std::string, int> want0 = {{"0", 1}, {"0pb", 0}, {"1", 1}, {"1pb", 1}, {"2", 0}, {"2pb", 1}};
  const std::map<std::string, int> want1 = {{"0b", 0}, {"0p", 1}, {"1b", 1}, {"1p", 1}, {"2b", 1}, {"2p", 1}};
  const BestResponseResult b0 = BestResponse(g, u, 0);
  const BestResponseResult b1 = BestResponse(g, u, 1);
  for (const auto& [name, a] : want0) EXPECT_EQ(b0.actions[g.FindInfoset(name)], a) << name;
  for (const auto& [name, a] : want1) EXPECT_EQ(b1.actions[g.FindInfoset(name)], a) << name;
  EXPECT_EQ(b1.actions[g.FindInfoset("0")], -1);
}

TEST(BestResponseTest, KuhnFirstActionAndOptimalFamily) {
  const TabularGame g = KuhnPoker();
  const NashConvResult first = NashConv(g, FirstActionPolicy(g));
  EXPECT_NEAR(first.nash_conv, 2.0, 1e-12);
  EXPECT_NEAR(first.exploitability, 1.0, 1e-12);
  for (double alpha : {0.0, 0.2, 1.0 / 3}) {
    const auto p = KuhnOptimalPolicy(g, alpha);
    CheckPolicy(g, p);
    const NashConvResult r = NashConv(g, p);
    EXPECT_NEAR(r.nash_conv, 0.0, 1e-12) << alpha;
    EXPECT_NEAR(r.ev0, -1.0 / 18, 1e-12) << alpha;
    EXPECT_NEAR(r.br_value[0], -1.0 / 18, 1e-12) << alpha;
    EXPECT_NEAR(r.br_value[1], 1.0 / 18, 1e-12) << alpha;
  }
}

TEST(BestResponseTest, LeducUniformAndFirstAction) {
  const TabularGame g = LeducPoker();
  EXPECT_EQ(g.num_infosets(), 936);  // OpenSpiel kNumInfoStates
  const NashConvResult r = NashConv(g, UniformPolicy(g));
  EXPECT_NEAR(r.nash_conv, 4.747222222222222, 1e-12);
  EXPECT_NEAR(r.exploitability, 2.373611111111111, 1e-12);
  const NashConvResult f = NashConv(g, FirstActionPolicy(g));
  EXPECT_NEAR(f.nash_conv, 2.0, 1e-12);
  EXPECT_NEAR(f.exploitability, 1.0, 1e-12);
}

TEST(BestResponseTest, MatrixGamesAtUniformAndAtNash) {
  const TabularGame rps = WeightedRps();
  EXPECT_NEAR(NashConv(rps, UniformPolicy(rps)).nash_conv, 2.0 / 3, 1e-12);
  const std::vector<double> nash_rps = {0.25, 0.5, 0.25, 0.25, 0.5, 0.25};
  EXPECT_NEAR(NashConv(rps, nash_rps).nash_conv, 0.0, 1e-12);

  const TabularGame bmp = BiasedMatchingPennies();
  const std::vector<double> nash_bmp = {1.0 / 3, 2.0 / 3, 1.0 / 3, 2.0 / 3};
  const NashConvResult r = NashConv(bmp, nash_bmp);
  EXPECT_NEAR(r.nash_conv, 0.0, 1e-12);
  EXPECT_NEAR(r.ev0, 1.0 / 3, 1e-12);
  // Uniform: row's best response gets max(1, 0) = 1; column's gets -min(1, 0) = 0 → NashConv 1.
  EXPECT_NEAR(NashConv(bmp, UniformPolicy(bmp)).nash_conv, 1.0, 1e-12);
}

}  // namespace
}  // namespace gtos::game
