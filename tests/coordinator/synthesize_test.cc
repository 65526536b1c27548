// The synthesis stage end to end on a tiny config (2 generations x 6 genomes x 3 scenarios x 2 s
// on Spielberg): outputs are bitwise identical for any thread count and executor, a resumed run
// equals an uninterrupted one, population.csv carries disjoint DPP subsets of the configured size.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/jobs/runtime.h"
#include "common/planner/race_setup.h"
#include "common/objective/population_file.h"
#include "common/objective/space.h"
#include "common/stats/ttest.h"
#include "common/tasks/synthesize_task.h"
#include "common/stages/synthesize.h"
#include "coordinator/run_dir.h"
#include "coordinator/synthesize.h"
#include "tests/support/test_paths.h"
#include "tests/coordinator/with_config.h"

namespace gtos::coord {
namespace {
namespace fs = std::filesystem;
using config::RunConfig;
using namespace objective;  // EvalTask, EvalResult, EvalContext, MakeScenarios

RunConfig Tiny() {
  RunConfig c;
  c.run.seed = 7;
  c.run.track = "Spielberg";
  c.Get<stages::SynthesizeSection>().generations = 2;
  c.Get<stages::SynthesizeSection>().population = 6;
  c.Get<stages::SynthesizeSection>().scenarios = 3;
  c.Get<stages::SynthesizeSection>().segment_s = 2.0;
  c.Get<stages::SynthesizeSection>().dpp_size = 2;
  c.Get<stages::SynthesizeSection>().eval_dpp_size = 0;  // the race stage's subsets: tested in race_stage_test
  c.Get<stages::SynthesizeSection>().d_near = 1.5;  // normalized: a wide P_no so that 2 x 2 DPP points fit
  return c;
}

const fs::path Lut() { return testing::TestLutPath(); }

StageContext Options(const fs::path& dir, int workers) {
  StageContext o;
  o.run_dir = dir;
  o.deploy_dir = testing::TracksDir().parent_path();
  o.lut_path = Lut();
  o.workers = workers;
  o.progress = false;
  return o;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One uninterrupted run on 2 threads, shared by the tests.
struct Reference {
  fs::path dir = testing::MakeTempDir("coord-ref");
  SynthesisSummary summary = [&] {
    PrepareRunDir(Tiny(), dir);
    return RunSynthesis(With(Tiny(), Options(dir, 2)));
  }();
};

Reference& Ref() {
  static Reference r;
  return r;
}

void ExpectSameOutputs(const fs::path& a, const fs::path& b) {
  for (const char* f : {"population.csv", "synthesize/state.json", "synthesize/summary.json",
                        "figures/cmaes_progress.png", "figures/objective_space.png"}) {
    ASSERT_TRUE(fs::exists(a / f)) << f;
    ASSERT_TRUE(fs::exists(b / f)) << f;
    EXPECT_TRUE(Read(a / f) == Read(b / f)) << f;
  }
}

TEST(SynthesizeTest, OutputsAreIdenticalForAnyThreadCount) {
  ASSERT_TRUE(Ref().summary.finished);
  for (int workers : {1, 3}) {
    const fs::path dir = testing::MakeTempDir("coord-threads");
    const SynthesisSummary s = RunSynthesis(With(Tiny(), Options(dir, workers)));
    EXPECT_TRUE(s.finished);
    ExpectSameOutputs(Ref().dir, dir);
  }
}

// A serial executor that runs a job's tasks in reverse order stands in for a distributed one:
// the stage only sees results by index.
class ReverseExecutor : public jobs::JobExecutor {
 public:
  explicit ReverseExecutor(std::atomic<int>* count) : count_(count) {}
  std::vector<std::string> Run(const jobs::JobSpec& job, const std::vector<std::string>& payloads,
                               const jobs::ProgressFn& progress) override {
    const auto ctx = jobs::MakeJobContext(job.kind, job.spec, jobs::AssetLocator(job.assets), jobs::JobEnvironment{Lut()});
    const auto runner = ctx->NewRunner();
    std::vector<std::string> out(payloads.size());
    for (std::size_t i = payloads.size(); i-- > 0;) {
      out[i] = runner->Run(payloads[i]);
      ++*count_;
    }
    if (progress) progress(static_cast<int>(payloads.size()), static_cast<int>(payloads.size()));
    return out;
  }

 private:
  std::atomic<int>* count_;
};

TEST(SynthesizeTest, AnyExecutorPlugsIntoTheTaskInterface) {
  const fs::path dir = testing::MakeTempDir("coord-exec");
  std::atomic<int> count{0};
  ReverseExecutor reverse(&count);
  StageContext o = Options(dir, 1);
  o.jobs = &reverse;
  EXPECT_TRUE(RunSynthesis(With(Tiny(), o)).finished);
  EXPECT_EQ(count.load(), 2 * 6);
  ExpectSameOutputs(Ref().dir, dir);
}

TEST(SynthesizeTest, ResumedRunEqualsUninterrupted) {
  const fs::path dir = testing::MakeTempDir("coord-resume");
  PrepareRunDir(Tiny(), dir);
  StageContext o = Options(dir, 2);
  // "killed" after generation 0 was persisted
  const SynthesisSummary first = RunSynthesis(With(Tiny(), o), /*max_generations=*/1);
  EXPECT_FALSE(first.finished);
  EXPECT_EQ(first.generations_done, 1);
  EXPECT_TRUE(fs::exists(dir / "synthesize" / "state.json"));
  EXPECT_FALSE(fs::exists(dir / "population.csv"));
  o.workers = 1;
  const SynthesisSummary second = RunSynthesis(With(Tiny(), o));
  EXPECT_TRUE(second.finished);
  EXPECT_EQ(second.generations_run, 1);
  ExpectSameOutputs(Ref().dir, dir);
  // Running a finished run again evaluates nothing and rewrites the same outputs.
  const SynthesisSummary third = RunSynthesis(With(Tiny(), o));
  EXPECT_EQ(third.generations_run, 0);
  ExpectSameOutputs(Ref().dir, dir);
  // The state belongs to its config.
  RunConfig other = Tiny();
  other.run.seed = 8;
  EXPECT_THROW(RunSynthesis(With(other, o)), Error);
}

struct Row {
  int generation = 0;
  std::vector<double> theta;
  double f_agg = 0, f_res = 0, crash = 0, overtake = 0;
  bool pf = false, no = false, d1 = false, d2 = false;
};

std::vector<Row> ReadPopulation(const fs::path& p, std::string* header) {
  std::ifstream in(p);
  std::getline(in, *header);
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    EXPECT_EQ(f.size(), 19u) << line;
    if (f.size() != 19u) continue;
    Row r;
    r.generation = std::stoi(f[1]);
    for (int i = 3; i < 11; ++i) r.theta.push_back(std::stod(f[i]));
    r.f_agg = std::stod(f[11]);
    r.f_res = std::stod(f[12]);
    r.crash = std::stod(f[13]);
    r.overtake = std::stod(f[14]);
    r.pf = f[15] == "1";
    r.no = f[16] == "1";
    r.d1 = f[17] == "1";
    r.d2 = f[18] == "1";
    rows.push_back(r);
  }
  return rows;
}

TEST(SynthesizeTest, PopulationCsvHoldsTheSetsAsDefined) {
  const Reference& ref = Ref();
  std::string header;
  const std::vector<Row> rows = ReadPopulation(ref.dir / "population.csv", &header);
  EXPECT_EQ(header,
            "id,generation,index,gamma,w_mc,w_al,w_hys,w_do,w_co,w_v1,w_v2,f_agg_m,f_res_s,crash_rate,"
            "overtake_rate,p_pf,p_no,p_dpp1,p_dpp2");
  ASSERT_EQ(rows.size(), 12u);  // P_all: 2 generations x 6 genomes
  const RunConfig c = Tiny();
  // Distances in the normalized Objective Space: V / the run's scale (objective_space.json).
  const objective::SpaceSpec space = objective::ReadSpaceSpec(ref.dir / "objective_space.json");
  EXPECT_EQ(space.units, objective::Units::kNormalized);
  EXPECT_EQ(space.inverse_over, objective::InverseOver::kNearOptimal);
  int d1 = 0, d2 = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    EXPECT_EQ(r.generation, static_cast<int>(i) / 6);
    for (int k = 0; k < 8; ++k) {
      EXPECT_GE(r.theta[k], AgentParams::Lower(k));
      EXPECT_LE(r.theta[k], AgentParams::Upper(k));
    }
    for (double rate : {r.crash, r.overtake}) {
      EXPECT_GE(rate, 0.0);
      EXPECT_LE(rate, 1.0);
      EXPECT_DOUBLE_EQ(rate * 3, std::round(rate * 3));  // a multiple of 1/3 (3 scenarios)
    }
    // P_pf: maximal in both f_agg and f_res, checked by brute force.
    bool dominated = false;
    for (const Row& o : rows) {
      dominated = dominated || (o.f_agg >= r.f_agg && o.f_res >= r.f_res && (o.f_agg > r.f_agg || o.f_res > r.f_res));
    }
    EXPECT_EQ(r.pf, !dominated) << i;
    // P_no: within d_near of a P_pf point.
    double nearest = 1e300;
    for (const Row& o : rows) {
      if (o.pf) {
        nearest = std::min(nearest, std::hypot((o.f_agg - r.f_agg) / space.scale.agg, (o.f_res - r.f_res) / space.scale.res));
      }
    }
    EXPECT_EQ(r.no, nearest <= c.Get<stages::SynthesizeSection>().d_near) << i;
    EXPECT_FALSE(r.d1 && r.d2) << i;  // disjoint
    if (r.d1 || r.d2) {
      EXPECT_TRUE(r.no) << i;
    }
    d1 += r.d1;
    d2 += r.d2;
  }
  EXPECT_EQ(d1, c.Get<stages::SynthesizeSection>().dpp_size);
  EXPECT_EQ(d2, c.Get<stages::SynthesizeSection>().dpp_size);
  EXPECT_EQ(ref.summary.dpp_sizes, (std::vector<int>{2, 2}));
}

// Without exploration bonuses a genome's archived V is its raw V, so the scale must be the sample
// standard deviation of generation 0's archived V on each axis; raw units keep V as measured.
TEST(SynthesizeTest, TheScaleIsTheSpreadOfGenerationZero) {
  RunConfig c = Tiny();
  c.Get<stages::SynthesizeSection>().generations = 1;
  c.Get<stages::SynthesizeSection>().overtake_agg_bonus = c.Get<stages::SynthesizeSection>().crash_agg_bonus = c.Get<stages::SynthesizeSection>().crash_res_bonus = 0.0;
  const fs::path dir = testing::MakeTempDir("coord-scale");
  PrepareRunDir(c, dir);
  EXPECT_TRUE(RunSynthesis(With(c, Options(dir, 2))).finished);
  const objective::Population p = objective::ReadPopulation(dir / "population.csv");
  std::vector<double> agg, res;
  for (const opt::GenomeRecord& r : p.archive.records()) {
    agg.push_back(r.v[0]);
    res.push_back(r.v[1]);
  }
  const objective::SpaceSpec s = objective::ReadSpaceSpec(dir / "objective_space.json");
  EXPECT_NEAR(s.scale.agg, stats::SampleStdDev(agg), 1e-12 * s.scale.agg);
  EXPECT_NEAR(s.scale.res, stats::SampleStdDev(res), 1e-12 * s.scale.res);
  c.objective.units = "raw";
  const fs::path raw_dir = testing::MakeTempDir("coord-raw");
  PrepareRunDir(c, raw_dir);
  EXPECT_TRUE(RunSynthesis(With(c, Options(raw_dir, 2))).finished);
  const objective::SpaceSpec raw = objective::ReadSpaceSpec(raw_dir / "objective_space.json");
  EXPECT_EQ(raw.units, objective::Units::kRaw);
  EXPECT_EQ(raw.scale, objective::ObjectiveScale{});
  // Generation 0 is the same genomes either way (the optimizer's units act from its selection).
  EXPECT_EQ(Read(raw_dir / "population.csv").substr(0, 200), Read(dir / "population.csv").substr(0, 200));
}

TEST(SynthesizeTest, FrontHypervolumeNeverDecreasesAndFiguresExist) {
  const Reference& ref = Ref();
  ASSERT_EQ(ref.summary.history.size(), 2u);
  for (std::size_t g = 1; g < ref.summary.history.size(); ++g) {
    EXPECT_GE(ref.summary.history[g].archive_hypervolume, ref.summary.history[g - 1].archive_hypervolume);
  }
  const nlohmann::json j = nlohmann::json::parse(Read(ref.dir / "synthesize" / "summary.json"));
  EXPECT_EQ(j["p_all"], 12);
  EXPECT_EQ(j["generations"].size(), 2u);
  for (const char* f : {"figures/cmaes_progress.png", "figures/objective_space.png"}) {
    const cv::Mat img = cv::imread((ref.dir / f).string());
    EXPECT_FALSE(img.empty()) << f;
    EXPECT_GT(img.cols, 600) << f;
  }
}

TEST(SynthesizeTest, TooSmallNearOptimalSetIsAClearError) {
  const fs::path dir = testing::MakeTempDir("coord-small");
  RunConfig c = Tiny();
  c.Get<stages::SynthesizeSection>().generations = 1;
  c.Get<stages::SynthesizeSection>().dpp_size = 4;  // 2 x 4 > 6 genomes
  try {
    RunSynthesis(With(c, Options(dir, 2)));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("synthesize.dpp_size"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir / "population.csv"));  // still written, without DPP flags
}

TEST(SynthesizeTest, ExecutorRethrowsATaskError) {
  const fs::path track_dir = testing::TrackDir("Spielberg");
  RunConfig c = Tiny();
  c.Get<stages::SynthesizeSection>().segment_s = 0.5;
  jobs::LocalJobExecutor ex(2, jobs::JobEnvironment{Lut()});
  const jobs::JobSpec job = tasks::SynthesizeJob(c, "t", track_dir, 0);
  std::vector<EvalTask> t(3);
  for (int i = 0; i < 3; ++i) {
    t[i].run_seed = 7;
    t[i].genome = i;
    t[i].scenarios = {0};
  }
  auto run = [&] {
    std::vector<std::string> payloads;
    for (const EvalTask& x : t) payloads.push_back(tasks::EncodeEvalTask(x));
    std::vector<EvalResult> out;
    for (const std::string& r : ex.Run(job, payloads, {})) out.push_back(tasks::DecodeEvalResult(r));
    return out;
  };
  t[1].scenarios = {7};  // outside the set of 3
  EXPECT_THROW(run(), Error);
  t[1].scenarios = {0};
  t[2].run_seed = 2;  // a task of another run
  EXPECT_THROW(run(), Error);
  t[2].run_seed = 7;
  t[1].scenarios = {2, 1};
  const std::vector<EvalResult> r = run();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1].genome, 1);
  EXPECT_EQ(r[1].outcomes.size(), 2u);
  EXPECT_TRUE(r[0].outcomes == r[2].outcomes);  // the same genome and scenario: the same outcome
}

}  // namespace
}  // namespace gtos::coord
