#include "common/tasks/ppo_task.h"

#include <chrono>
#include <memory>

#include "common/core/error.h"
#include "common/io/bytes.h"
#include "common/io/json_file.h"
#include "common/jobs/runtime.h"
#include "common/rl/policy_file.h"
#include "common/rl/ppo.h"
#include "common/rl/racing_env.h"
#include "common/tasks/register.h"

namespace gtos::tasks {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::uint32_t kPpoTag = 0x50504F31;  // "PPO1"

class PpoContext;

class PpoRunner : public jobs::TaskRunner {
 public:
  explicit PpoRunner(const PpoContext* c) : c_(c) {}
  std::string Run(std::string_view payload) override;

 private:
  const PpoContext* c_;
};

class PpoContext : public jobs::JobContext {
 public:
  PpoContext(const json& j, const jobs::AssetLocator& assets, bool progress) : progress_(progress) {
    auto need = [&](const char* k, bool ok) {
      if (!j.contains(k) || !ok) throw Error(std::string("single.ppo job spec: missing or mistyped '") + k + "'");
    };
    need("track", j.contains("track") && j["track"].is_string());
    need("mode", j.contains("mode") && j["mode"].is_string());
    need("steps", j.contains("steps") && j["steps"].is_number_integer());
    need("seed", j.contains("seed") && j["seed"].is_number_unsigned());
    need("threads", j.contains("threads") && j["threads"].is_number_integer());
    track_ = std::make_unique<TrackModel>(TrackModel::Load(assets.Dir(j["track"].get<std::string>())));
    env_.mode = rl::ParseRacingMode(j["mode"].get<std::string>(), "single.ppo job spec: mode");
    env_.Validate();
    config_ = rl::PpoConfig::PaperRacing(env_.mode == rl::RacingMode::kContinuous);
    config_.total_steps = j["steps"].get<std::int64_t>();
    config_.seed = j["seed"].get<std::uint64_t>();
    config_.threads = j["threads"].get<int>();
    if (config_.total_steps < config_.batch_size() || config_.total_steps > 100000000) {
      throw Error("single.ppo job spec: steps = " + std::to_string(config_.total_steps) + " must be in [" +
                  std::to_string(config_.batch_size()) + " (one batch), 1e8]");
    }
    if (config_.threads < 1 || config_.threads > 64) throw Error("single.ppo job spec: threads must be in [1, 64]");
    config_.Validate();
  }
  std::unique_ptr<jobs::TaskRunner> NewRunner() const override { return std::make_unique<PpoRunner>(this); }

  PpoResult Train() const {
    const auto t0 = std::chrono::steady_clock::now();
    rl::PpoTrainer trainer(config_, [&](int) { return std::make_unique<rl::RacingEnv>(*track_, env_); });
    int next_pct = 10;
    const std::int64_t total = static_cast<std::int64_t>(config_.num_iterations()) * config_.batch_size();
    rl::TrainPpo(&trainer, [&](const rl::PpoTrainer& t, const rl::IterationStats& s) {
      const int pct = static_cast<int>(100 * s.global_step / std::max<std::int64_t>(1, total));
      if (progress_ && pct >= next_pct) {
        std::fprintf(stderr, "single.ppo %s %s: %d%% (%lld steps, %zu episodes)\n", track_->name().c_str(),
                     rl::RacingModeName(env_.mode), pct, static_cast<long long>(s.global_step), t.episodes().size());
        next_pct = (pct / 10 + 1) * 10;
      }
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    PpoResult r;
    r.policy = rl::EncodePolicy(trainer.Snapshot());
    const auto& eps = trainer.episodes();
    double last20 = 0.0;
    const std::size_t k = std::min<std::size_t>(20, eps.size());
    for (std::size_t i = eps.size() - k; i < eps.size(); ++i) last20 += eps[i].ret;
    r.summary = {{"track", track_->name()},
                 {"mode", rl::RacingModeName(env_.mode)},
                 {"steps", trainer.global_step()},
                 {"episodes", eps.size()},
                 {"return_mean_last20", k > 0 ? last20 / static_cast<double>(k) : 0.0},
                 {"config", config_.ToJson()},
                 {"wall_s", wall},
                 {"steps_per_s", wall > 0 ? static_cast<double>(trainer.global_step()) / wall : 0.0}};
    return r;
  }

 private:
  bool progress_;
  std::unique_ptr<TrackModel> track_;
  rl::RacingEnvConfig env_;
  rl::PpoConfig config_;
};

std::string PpoRunner::Run(std::string_view payload) {
  if (jobs::DecodeTaskIndex(payload) != 0) throw Error("a single.ppo job has one task (0)");
  return EncodePpoResult(c_->Train());
}

std::unique_ptr<jobs::JobContext> MakeContext(const std::string& spec, const jobs::AssetLocator& assets,
                                              const jobs::JobEnvironment& env) {
  const json j = json::parse(spec, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error("single.ppo job spec: not a JSON object");
  return std::make_unique<PpoContext>(j, assets, env.progress);
}

}  // namespace

std::string EncodePpoResult(const PpoResult& r) {
  io::ByteWriter w;
  w.Put(kPpoTag);
  w.PutString(r.summary.dump());
  w.PutString(r.policy);
  return w.Take();
}

PpoResult DecodePpoResult(std::string_view bytes) {
  io::ByteReader rd(bytes, "single.ppo result");
  if (rd.Get<std::uint32_t>() != kPpoTag) throw Error("single.ppo result: wrong record type or format version");
  PpoResult r;
  r.summary = io::ParseJsonStrict(rd.GetString(), "single.ppo result: the summary");  // depth-limited (from the bus)
  if (!r.summary.is_object()) throw Error("single.ppo result: the summary is not a JSON object");
  r.policy = rd.GetString();
  rd.ExpectEnd();
  (void)rl::DecodePolicy(r.policy, "single.ppo result");
  return r;
}

GTOS_TASK_KINDS(ppo) {
  jobs::RegisterTaskKind({kKindSinglePpo, "trainer", MakeContext, [](std::string_view r) { (void)DecodePpoResult(r); }});
}

}  // namespace gtos::tasks
