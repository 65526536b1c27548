// The run report (common/report/tables.h) from the stages' own JSON: one run's Table 2 row is its
// race report's per-variant test; several runs give each run's Δ, whether the sign holds, and the
// paired t-test of all runs' variants pooled. Oracle: Student's sleep data (Cushny & Peebles),
// split over two "runs" of 5 variants: pooled, t = −4.062, df = 9, p = 0.00283 (R's t.test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/core/csv.h"
#include "common/io/atomic_file.h"
#include "common/report/tables.h"
#include "common/stages/race.h"
#include "common/stages/train.h"
#include "common/stats/ttest.h"
#include "tests/support/test_paths.h"

namespace gtos::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using stages::DecisionsMarkdown;
using stages::ModelMarkdown;

const std::vector<double> kGroup1 = {0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
const std::vector<double> kGroup2 = {1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};

json MeanSdOf(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= static_cast<double>(x.size());
  double sq = 0.0;
  for (double v : x) sq += (v - m) * (v - m);
  return {{"mean", m}, {"sd", std::sqrt(sq / static_cast<double>(x.size() - 1))}};
}

// A run directory with one seen-map race report whose non_gt row has these variant win rates.
fs::path FakeRun(const std::string& tag, const std::vector<double>& gt, const std::vector<double>& non_gt) {
  const fs::path d = testing::MakeTempDir("report-" + tag);
  fs::create_directories(d / "race");
  const stats::PairedTTestResult t = stats::PairedTTest(gt, non_gt);
  const json kind = {{"games", 4 * gt.size()},
                     {"ego_variants", gt.size()},
                     {"gt_win_rate_by_variant", MeanSdOf(gt)},
                     {"non_gt_win_rate_by_variant", MeanSdOf(non_gt)},
                     {"variant_win_rates", {{"gt", gt}, {"non_gt", non_gt}}},
                     {"win_ttest_over_variants", {{"mean_diff", t.mean_diff}, {"ci95", {t.ci_low, t.ci_high}}, {"p_two_sided", t.p_two_sided}}},
                     {"theta_differs_rate", 0.9},
                     {"outcome_differs_rate", 0.2},
                     {"gt_win_rate", 0.5},
                     {"non_gt_win_rate", 0.4},
                     {"win_ttest_paired", {{"p_two_sided", 0.3}}}};
  io::WriteJsonAtomic(d / "race" / "report.json",
                      {{"track", "Spielberg"}, {"seen_track", true}, {"per_opponent_kind", {{"non_gt", kind}}}});
  return d;
}

std::string Fmt3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.3f", x);
  return buf;
}

TEST(ReportTest, OneRunIsItsRaceReportAndSeveralPoolTheirVariants) {
  const std::vector<double> a1(kGroup1.begin(), kGroup1.begin() + 5), a2(kGroup1.begin() + 5, kGroup1.end());
  const std::vector<double> b1(kGroup2.begin(), kGroup2.begin() + 5), b2(kGroup2.begin() + 5, kGroup2.end());
  const json r1 = RunReport(FakeRun("a", a1, b1)), r2 = RunReport(FakeRun("b", a2, b2));
  // One run: the row is the run's own test.
  const json one = Summary({r1});
  ASSERT_EQ(one["table2"]["rows"].size(), 1u);
  const json& row1 = one["table2"]["rows"][0];
  EXPECT_EQ(row1["opponent"], "non_gt");
  EXPECT_DOUBLE_EQ(row1["runs"][0]["diff"].get<double>(), stats::PairedTTest(a1, b1).mean_diff);
  EXPECT_TRUE(row1["pooled_over_runs"].is_null());
  EXPECT_DOUBLE_EQ(row1["paper_diff"].get<double>(), 0.054);
  // Two runs: each Δ, the sign (both negative here), and the pooled test = the whole sleep data.
  const json two = Summary({r1, r2});
  const json& row = two["table2"]["rows"][0];
  EXPECT_TRUE(row["sign_holds_across_runs"].get<bool>());
  const json& pooled = row["pooled_over_runs"];
  ASSERT_TRUE(pooled.is_object());
  EXPECT_EQ(pooled["n"].get<int>(), 10);
  EXPECT_NEAR(pooled["diff"].get<double>(), -1.58, 1e-12);
  EXPECT_NEAR(pooled["p"].get<double>(), 0.00283, 5e-6);
  const std::string md = Markdown({r1, r2});
  EXPECT_NE(md.find("-1.580"), std::string::npos) << md;
  EXPECT_NE(md.find("(0.0028, 10)"), std::string::npos) << md;
  // One line per run: the mean Δ over its rows and how many are significant.
  const std::string cmp = CompareMarkdown({r1, r2});
  EXPECT_NE(cmp.find(Fmt3(stats::PairedTTest(a1, b1).mean_diff) + " (0/1)"), std::string::npos) << cmp;
  // A run whose sign differs: the row does not count.
  const json r3 = RunReport(FakeRun("c", b1, a1));
  EXPECT_FALSE(Summary({r1, r3})["table2"]["rows"][0]["sign_holds_across_runs"].get<bool>());
}

// The model section comes from the train stage's sidecar, the decision shares from the race
// report's gt_action_counts, the stage table from stage_times.json: each number as given, the
// shares as counts / total, the constant's action as the argmax of its per-action means.
TEST(ReportTest, ModelDecisionsAndStagesSectionsShowTheirFiles) {
  const fs::path d = FakeRun("sections", {0.5, 0.6}, {0.4, 0.5});
  json report = json::parse(gtos::ReadFileText(d / "race" / "report.json"));
  report["per_opponent_kind"]["non_gt"]["gt_action_counts"] = {30, 10, 0, 60};
  report["per_opponent_kind"]["non_gt"]["control"] = {
      {"variant_win_rates", {0.5, 0.6}},
      {"when_gt_deviates",
       {{"starts", 12},
        {"gt_minus_control_gap_ttest", {{"mean_diff", -1.25}, {"ci95", {-2.5, 0.0}}, {"p_two_sided", 0.05}}},
        {"gt_wins_control_loses", 1},
        {"control_wins_gt_loses", 3},
        {"gt_collisions", 2},
        {"control_collisions", 0}}}};
  io::WriteJsonAtomic(d / "race" / "report.json", report);
  fs::create_directories(d / "model");
  io::WriteJsonAtomic(
      d / "model" / "regret_mlp.json",
      {{"validation", {{"argmax_agreement", 0.8125}, {"regret_given_up_mean_m", 0.0625}, {"regret_given_up_when_differs_m", 0.3125}, {"infosets", 16}}},
       {"baselines",
        {{"constant_per_action", {{"argmax_agreement", 0.75}, {"regret_given_up_mean_m", 0.125}, {"per_action_mean_m", {-1.0, -2.0, 0.5, 0.25}}}},
         {"uniform_random", {{"argmax_agreement", 0.25}, {"regret_given_up_mean_m", 1.5}}}}},
       {"split", {{"val_trees", {1, 4, 7}}}},
       {"training", {{"epochs", 2000}, {"epochs_run", 321}, {"best_epoch", 221}, {"early_stopped", true}, {"wall_s", 12.5}}}});
  io::WriteJsonAtomic(d / "stage_times.json", {{"train", {{"wall_s", 12.75}, {"executor", "dds"}, {"workers", 2}}},
                                               {"synthesize", {{"wall_s", 100.0}, {"executor", "dds"}, {"workers", 2}}}});
  const json run = RunReport(d);
  const std::string model = ModelMarkdown(run);
  EXPECT_NE(model.find("3 trees held out (16 infosets)"), std::string::npos) << model;
  EXPECT_NE(model.find("| regret MLP | 0.812 | 0.062 | 0.312 |"), std::string::npos) << model;
  EXPECT_NE(model.find("| uniform random | 0.250 | 1.500 | n/a |"), std::string::npos) << model;
  EXPECT_NE(model.find("always takes f_res+eps"), std::string::npos) << model;
  EXPECT_NE(model.find("321 of 2000 epochs (stopped early; best epoch 221)"), std::string::npos) << model;
  const std::string dec = DecisionsMarkdown(run);
  EXPECT_NE(dec.find("| non-GT | Spielberg | 100 | 0.30 | 0.10 | 0.00 | 0.60 | 12 | -1.25 [-2.50, +0.00] (0.05) | 1 / 3 | 2 / 0 |"),
            std::string::npos)
      << dec;
  const std::string st = StagesMarkdown(run);
  EXPECT_LT(st.find("| synthesize | 100.0 | dds | 2 |"), st.find("| train | 12.8 | dds | 2 |")) << st;
  EXPECT_NE(st.find("| total | 112.8 |"), std::string::npos) << st;
  // Without the files: no sections.
  const json bare = RunReport(FakeRun("bare", {0.5, 0.6}, {0.4, 0.5}));
  EXPECT_EQ(ModelMarkdown(bare), "");
  EXPECT_EQ(StagesMarkdown(bare), "");
}

TEST(ReportTest, AStageReportOfTheWrongShapeIsOneClearError) {
  const fs::path d = FakeRun("bad", {0.5, 0.6}, {0.4, 0.5});
  for (const char* text : {R"({"track": "x", "seen_track": true, "per_opponent_kind": 5})",
                           R"({"track": 3, "seen_track": true, "per_opponent_kind": {}})",
                           R"({"track": "x", "per_opponent_kind": {}})",
                           R"({"track": "x", "seen_track": true, "per_opponent_kind": {"non_gt": {"games": "many"}}})"}) {
    io::WriteFileAtomic(d / "race" / "report.json", text);
    try {
      RunReport(d);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("report.json: "), std::string::npos) << m;
      EXPECT_NE(m.find("not a race stage report"), std::string::npos) << m;
    }
  }
}

}  // namespace
}  // namespace gtos::report
