// The policy file: a saved policy reloads equal and acts bitwise the same; damaged files are
// refused with one line naming the file and what is wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "common/core/error.h"
#include "common/rl/cartpole.h"
#include "common/rl/policy_file.h"
#include "common/rl/ppo.h"
#include "tests/rl/toy_envs.h"

namespace gtos::rl {
namespace {

std::filesystem::path TempDir() {
  const auto d = std::filesystem::temp_directory_path() / ("gtos_rl_policy_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

PolicyModel TrainedContinuous() {
  PpoConfig c = PpoConfig::CleanRlContinuous();
  c.num_envs = 2;
  c.num_steps = 64;
  c.num_minibatches = 4;
  c.update_epochs = 2;
  c.total_steps = 256;
  PpoTrainer t(c, [](int) { return std::make_unique<testing::PointEnv>(); });
  TrainPpo(&t, {});
  return t.Snapshot();
}

PolicyModel TrainedDiscrete() {
  PpoConfig c = PpoConfig::CleanRlDiscrete();
  c.num_steps = 32;
  c.total_steps = 256;
  PpoTrainer t(c, [](int) { return std::make_unique<CartPole>(); });
  TrainPpo(&t, {});
  return t.Snapshot();
}

void ExpectActsTheSame(const PolicyModel& a, const PolicyModel& b) {
  PolicyRunner ra(a), rb(b);
  Rng obs_rng(11), sa(5), sb(5);
  std::vector<float> obs(static_cast<std::size_t>(a.shape.obs_dim));
  std::vector<float> va(static_cast<std::size_t>(a.shape.head)), vb(va.size());
  const bool cont = a.shape.kind == PolicyKind::kContinuous;
  for (int k = 0; k < 200; ++k) {
    for (float& o : obs) o = static_cast<float>(obs_rng.Uniform(-2, 2));
    for (bool det : {true, false}) {
      int ia = -1, ib = -2;
      ra.Act(obs, det, &sa, &ia, cont ? std::span<float>(va) : std::span<float>());
      rb.Act(obs, det, &sb, &ib, cont ? std::span<float>(vb) : std::span<float>());
      EXPECT_EQ(ia, ib);
      EXPECT_EQ(va, vb);
      const auto ha = ra.last_head(), hb = rb.last_head();
      EXPECT_TRUE(std::equal(ha.begin(), ha.end(), hb.begin()));
    }
    EXPECT_EQ(ra.Value(obs), rb.Value(obs));
  }
}

TEST(PolicyFile, SavedPoliciesReloadAndActBitwiseTheSame) {
  const auto dir = TempDir();
  for (const PolicyModel& m : {TrainedContinuous(), TrainedDiscrete()}) {
    const auto path = dir / "p.gtospol";
    const std::string sha = SavePolicy(path, m);
    EXPECT_EQ(sha.size(), 64u);
    const PolicyModel back = LoadPolicy(path);
    EXPECT_TRUE(back == m);
    EXPECT_EQ(back.normalize_obs, m.shape.kind == PolicyKind::kContinuous);
    ExpectActsTheSame(m, back);
    // Encoding is a pure function of the model.
    EXPECT_EQ(EncodePolicy(back), EncodePolicy(m));
  }
  std::filesystem::remove_all(dir);
}

std::string ErrorOf(const std::filesystem::path& p) {
  try {
    LoadPolicy(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PolicyFile, CorruptFilesAreRefusedWithOneLine) {
  const auto dir = TempDir();
  const std::string good = EncodePolicy(TrainedDiscrete());
  auto write = [&](const std::string& name, const std::string& bytes) {
    const auto p = dir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  };
  struct Case {
    std::string name, bytes, expect;
  };
  std::string payload_flip = good, header_flip = good, bad_magic = good;
  payload_flip[payload_flip.size() - 7] ^= 0x10;
  header_flip[40] ^= 0x01;  // inside the hidden widths / metadata
  bad_magic[0] = 'X';
  const std::vector<Case> cases{
      {"payload.gtospol", payload_flip, "corrupt policy file (payload SHA-256 mismatch)"},
      {"header.gtospol", header_flip, "corrupt policy file (header SHA-256 mismatch)"},
      {"magic.gtospol", bad_magic, "not a GTOS policy file"},
      {"short.gtospol", good.substr(0, good.size() - 100), "truncated policy file"},
      {"tiny.gtospol", good.substr(0, 10), "truncated policy file"},
      {"long.gtospol", good + "x", "corrupt policy file"},
  };
  for (const Case& c : cases) {
    const auto p = write(c.name, c.bytes);
    const std::string e = ErrorOf(p);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
    EXPECT_EQ(e.rfind(p.string() + ": ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  EXPECT_NE(ErrorOf(dir / "missing.gtospol").find("cannot open the policy file"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gtos::rl
