// The model file: save → load gives the same model and bitwise the same predictions; every
// corrupt byte, every truncation, a wrong magic or version, trailing bytes and a mismatched
// feature layout are refused with a one-line error naming the file.
#include "common/nn/model_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/core/error.h"
#include "common/io/sha256.h"
#include "tests/support/test_paths.h"

namespace gtos::nn {
namespace {

namespace fs = std::filesystem;

MlpModel SmallModel(const MlpSpec& spec, std::uint64_t seed) {
  const ParamLayout layout(spec);
  MlpModel m;
  m.spec = spec;
  m.params = Eigen::VectorXf::Zero(layout.size());
  Rng rng(seed);
  InitPytorchDefault<float>(spec, layout, &rng, std::span<float>(m.params.data(), m.params.size()));
  m.standardizer = Standardizer::Identity(spec.inputs());
  for (int j = 0; j < spec.inputs(); ++j) {
    m.standardizer.mean[j] = 0.1f * static_cast<float>(j);
    m.standardizer.scale[j] = 1.0f + 0.5f * static_cast<float>(j);
  }
  m.feature_layout_hash = FeatureLayoutHash({"a", "b", "c"});
  m.train_config_hash = io::Sha256Hex("train: {}");
  return m;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The error message of decoding bytes ("" when it decodes).
std::string DecodeError(const std::string& bytes, const std::string& layout_hash) {
  try {
    DecodeModel(bytes, "model.gtosnn", layout_hash);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFileTest, SaveLoadGivesBitwiseIdenticalPredictions) {
  const MlpModel m = SmallModel(MlpSpec{{40, 2048, 1}, Activation::kLeakyRelu}, 3);
  const fs::path path = testing::MakeTempDir("nn_model") / "regret_mlp.gtosnn";
  const std::string sha = SaveModel(path, m);
  EXPECT_EQ(sha, io::Sha256File(path));
  const MlpModel back = LoadModel(path, m.feature_layout_hash);
  EXPECT_EQ(back, m);
  Rng rng(5);
  std::vector<float> rows(4 * 40);
  for (float& v : rows) v = static_cast<float>(rng.Uniform(-3, 3));
  Predictor a(m, 4), b(back, 4);
  float pa[4], pb[4];
  a.Predict(rows.data(), 4, pa);
  b.Predict(rows.data(), 4, pb);
  EXPECT_EQ(std::memcmp(pa, pb, sizeof(pa)), 0);
  EXPECT_NE(pa[0], pa[1]);
  // Standardization is applied: the same rows, pre-standardized, through an identity
  // standardizer give the same outputs.
  MlpModel raw = back;
  raw.standardizer = Standardizer::Identity(40);
  std::vector<float> st(rows.size());
  for (int r = 0; r < 4; ++r) m.standardizer.Apply(rows.data() + r * 40, st.data() + r * 40);
  Predictor c(raw, 4);
  float pc[4];
  c.Predict(st.data(), 4, pc);
  EXPECT_EQ(std::memcmp(pa, pc, sizeof(pa)), 0);
}

TEST(ModelFileTest, EveryCorruptByteIsRefused) {
  const MlpModel m = SmallModel(MlpSpec{{3, 4, 2, 1}, Activation::kTanh}, 4);
  const std::string good = EncodeModel(m);
  ASSERT_EQ(DecodeError(good, m.feature_layout_hash), "");
  for (std::size_t i = 0; i < good.size(); ++i) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x20);
    const std::string err = DecodeError(bad, m.feature_layout_hash);
    EXPECT_NE(err, "") << "byte " << i << " flipped and accepted";
    EXPECT_EQ(err.rfind("model.gtosnn: ", 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

TEST(ModelFileTest, EveryTruncationAndTrailingBytesAreRefused) {
  const MlpModel m = SmallModel(MlpSpec{{3, 5, 1}, Activation::kRelu}, 5);
  const std::string good = EncodeModel(m);
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::string err = DecodeError(good.substr(0, n), "");
    EXPECT_NE(err.find("truncated"), std::string::npos) << n << " bytes: " << err;
  }
  EXPECT_NE(DecodeError(good + "x", "").find("corrupt"), std::string::npos);
}

TEST(ModelFileTest, OutputOffsetRoundTripsAndIsAddedToTheNetworksOutput) {
  // A network whose weights are all zero outputs 0, so the prediction is offset·x exactly: with
  // the one-hot action columns carrying per-action means, this is the constant-per-action predictor.
  MlpModel m = SmallModel(MlpSpec{{3, 5, 1}, Activation::kLeakyRelu}, 7);
  m.params.setZero();
  m.output_offset.resize(3);
  m.output_offset << 0.25f, -1.5f, 0.0f;
  const std::string bytes = EncodeModel(m);
  EXPECT_EQ(bytes.size(), EncodeModel(SmallModel(MlpSpec{{3, 5, 1}, Activation::kLeakyRelu}, 7)).size() + 3 * 4);
  const MlpModel back = DecodeModel(bytes, "m", m.feature_layout_hash);
  EXPECT_EQ(back, m);
  Predictor p(back, 3);
  const float rows[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // one-hot "actions" 0, 1, 2
  float out[3];
  p.Predict(rows, 3, out);
  EXPECT_EQ(out[0], 0.25f);
  EXPECT_EQ(out[1], -1.5f);
  EXPECT_EQ(out[2], 0.0f);
  // A model without an offset has no flag and decodes with an empty one.
  EXPECT_EQ(DecodeModel(EncodeModel(SmallModel(MlpSpec{{3, 5, 1}, Activation::kLeakyRelu}, 7)), "m", "").output_offset.size(), 0);
}

TEST(ModelFileTest, VersionOneFilesAreStillRead) {
  // Version 1: no flags field, no offset. Built from a version 2 encoding of an offset-free model
  // by dropping the flags word and redoing the header hash.
  const MlpModel m = SmallModel(MlpSpec{{3, 5, 1}, Activation::kTanh}, 8);
  const std::string v2 = EncodeModel(m);
  std::uint32_t header = 0;
  std::memcpy(&header, v2.data() + 12, 4);
  std::string h = v2.substr(0, 20) + v2.substr(24, header - 24 - 64);
  h[8] = 1;
  const std::uint32_t h1 = header - 4;
  std::memcpy(h.data() + 12, &h1, 4);
  h += io::Sha256Hex(h);
  const std::string v1 = h + v2.substr(header);
  EXPECT_EQ(DecodeModel(v1, "v1", m.feature_layout_hash), m);
}

TEST(ModelFileTest, WrongMagicVersionAndLayoutNameTheProblem) {
  const MlpModel m = SmallModel(MlpSpec{{3, 5, 1}, Activation::kLeakyRelu}, 6);
  const std::string good = EncodeModel(m);
  std::string magic = good;
  magic[0] = 'X';
  EXPECT_NE(DecodeError(magic, "").find("not a GTOS model file"), std::string::npos);
  std::string version = good;
  version[8] = 3;
  EXPECT_NE(DecodeError(version, "").find("format version 3, this build reads versions 1 to 2"), std::string::npos);
  const std::string other = FeatureLayoutHash({"a", "b", "d"});
  EXPECT_NE(DecodeError(good, other).find("feature layout mismatch"), std::string::npos);
  EXPECT_NE(FeatureLayoutHash({"ab", "c"}), FeatureLayoutHash({"a", "bc"}));
  // A file that is not there, through LoadModel: the message names it.
  const fs::path missing = testing::MakeTempDir("nn_model") / "none.gtosnn";
  try {
    LoadModel(missing, "");
    ADD_FAILURE() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
  }
  // On disk: a byte flipped in the payload of a saved file.
  const fs::path path = missing.parent_path() / "m.gtosnn";
  SaveModel(path, m);
  std::string bytes = ReadBytes(path);
  bytes[bytes.size() - 3] = static_cast<char>(bytes[bytes.size() - 3] ^ 1);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  try {
    LoadModel(path, m.feature_layout_hash);
    ADD_FAILURE() << "loaded a corrupt file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": corrupt model file (payload SHA-256"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gtos::nn
