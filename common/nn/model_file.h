// The model file (.gtosnn): a trained network with its input standardization, versioned and
// checksummed, written atomically. All integers little endian.
//
//   offset  size        field
//   0       8           magic "GTOSNN\r\n"
//   8       4           u32 format version (kModelFormatVersion)
//   12      4           u32 header size H in bytes (everything before the payload)
//   16      4           u32 activation (0 leaky_relu, 1 relu, 2 tanh, 3 linear)
//   20      4           u32 flags (version 2 only): bit 0 = the payload has an output offset
//   ..      4           u32 number of layer sizes L+1
//   24      4(L+1)      i32 layer sizes (inputs, hidden..., outputs)
//   ..      64          feature layout hash: SHA-256 hex of the feature names joined by '\n'
//   ..      64          training config hash: SHA-256 hex of the effective training config
//   ..      8           u64 payload size P in bytes
//   ..      64          payload SHA-256 (hex)
//   H−64    64          header SHA-256 (hex) of bytes [0, H − 64)
//   H       P           payload, float32: mean[inputs], scale[inputs], offset[inputs] if
//                       flag bit 0, then per layer W (out x in, column-major) and b (out); no padding
// Version 1 (no flags field, no offset) is still read. The output offset is a linear term on the
// raw features added to the network's (single) output: out = net((x − mean)/scale) + offset·x. The
// trainer's target_baseline: action_mean puts the training mean per action on the one-hot action
// columns, so the network learns the residual over the constant-per-action predictor.
// The file size is exactly H + P. Loading checks, in this order: size, magic, version, header
// size, header SHA-256, layer sizes, payload size, payload SHA-256, finite values and positive
// scales, and the feature layout hash against the caller's; each failure is a one-line
// gtos::Error naming the file ("<file>: ...").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/nn/mlp.h"
#include "common/nn/standardizer.h"

namespace gtos::nn {

inline constexpr char kModelMagic[8] = {'G', 'T', 'O', 'S', 'N', 'N', '\r', '\n'};
inline constexpr unsigned kModelFormatVersion = 2;

// SHA-256 hex of the names joined by '\n' (the order matters).
std::string FeatureLayoutHash(const std::vector<std::string>& names);

struct MlpModel {
  MlpSpec spec;
  Standardizer standardizer;     // spec.inputs() features
  Eigen::VectorXf params;        // ParamLayout(spec).size(), padding zero
  Eigen::VectorXf output_offset;  // empty (none) or spec.inputs() weights on the raw features
  std::string feature_layout_hash;  // 64 hex
  std::string train_config_hash;    // 64 hex
  bool operator==(const MlpModel& o) const {
    return spec == o.spec && standardizer == o.standardizer && params.size() == o.params.size() && params == o.params &&
           output_offset.size() == o.output_offset.size() && output_offset == o.output_offset &&
           feature_layout_hash == o.feature_layout_hash && train_config_hash == o.train_config_hash;
  }
};

std::string EncodeModel(const MlpModel& model);
// `where` names the source in errors. An empty expected hash skips the layout check.
MlpModel DecodeModel(std::string_view bytes, const std::string& where, const std::string& expected_layout_hash);

// Atomic write (temp + fsync + rename); returns the file's SHA-256.
std::string SaveModel(const std::filesystem::path& path, const MlpModel& model);
// Refuses a model whose feature layout hash differs from expected_layout_hash (a hash, see
// FeatureLayoutHash), naming both.
MlpModel LoadModel(const std::filesystem::path& path, const std::string& expected_layout_hash);

// Inference for the online agent: preallocated for up to max_rows samples, no allocation per call.
class Predictor {
 public:
  Predictor(const MlpModel& model, int max_rows);
  // features: rows x inputs, row-major (a dataset's rows); out: rows x outputs, row-major. The
  // output offset, if any, is added (in float, after the network).
  void Predict(const float* features, int rows, float* out);
  const MlpModel& model() const { return model_; }

 private:
  MlpModel model_;
  ParamLayout layout_;
  Matrix<float> x_;
  Workspace<float> ws_;
};

}  // namespace gtos::nn
