#include "common/nn/model_file.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/core/error.h"
#include "common/io/bytes.h"
#include "common/core/file.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"

namespace gtos::nn {
namespace {

static_assert(std::endian::native == std::endian::little, "the model file is little endian");

constexpr std::size_t kHashHex = 64;

void PutU32(std::string* out, std::uint32_t v) { out->append(reinterpret_cast<const char*>(&v), 4); }
void PutU64(std::string* out, std::uint64_t v) { out->append(reinterpret_cast<const char*>(&v), 8); }
void PutFloats(std::string* out, const float* p, Eigen::Index n) {
  out->append(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n) * sizeof(float));
}

bool IsHex64(std::string_view s) {
  if (s.size() != kHashHex) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::string Payload(const MlpModel& m) {
  const ParamLayout layout(m.spec);
  std::string p;
  PutFloats(&p, m.standardizer.mean.data(), m.standardizer.mean.size());
  PutFloats(&p, m.standardizer.scale.data(), m.standardizer.scale.size());
  PutFloats(&p, m.output_offset.data(), m.output_offset.size());
  for (int l = 0; l < m.spec.num_layers(); ++l) {
    const Eigen::Index in = m.spec.sizes[static_cast<std::size_t>(l)], out = m.spec.sizes[static_cast<std::size_t>(l) + 1];
    PutFloats(&p, m.params.data() + layout.weights(l), out * in);
    PutFloats(&p, m.params.data() + layout.bias(l), out);
  }
  return p;
}

constexpr std::uint32_t kFlagOffset = 1;

std::uint64_t PayloadBytes(const MlpSpec& spec, bool offset) {
  const ParamLayout layout(spec);
  return ((offset ? 3 : 2) * static_cast<std::uint64_t>(spec.inputs()) + static_cast<std::uint64_t>(layout.num_values())) *
         sizeof(float);
}

}  // namespace

std::string FeatureLayoutHash(const std::vector<std::string>& names) {
  std::string joined;
  for (std::size_t i = 0; i < names.size(); ++i) joined += (i ? "\n" : "") + names[i];
  return io::Sha256Hex(joined);
}

std::string EncodeModel(const MlpModel& m) {
  m.spec.Validate();
  GTOS_CHECK(m.standardizer.features() == m.spec.inputs(), "standardizer size differs from the inputs");
  GTOS_CHECK(m.params.size() == ParamLayout(m.spec).size(), "parameter vector size differs from the layout");
  GTOS_CHECK(m.output_offset.size() == 0 || (m.output_offset.size() == m.spec.inputs() && m.spec.outputs() == 1),
             "output offset: empty, or one weight per input of a single-output network");
  GTOS_CHECK(IsHex64(m.feature_layout_hash) && IsHex64(m.train_config_hash), "hashes must be 64 lower-case hex");
  const std::string payload = Payload(m);
  std::string h(kModelMagic, sizeof(kModelMagic));
  PutU32(&h, kModelFormatVersion);
  const std::size_t header_bytes = 8 + 5 * 4 + 4 * m.spec.sizes.size() + 3 * kHashHex + 8 + kHashHex;
  PutU32(&h, static_cast<std::uint32_t>(header_bytes));
  PutU32(&h, static_cast<std::uint32_t>(m.spec.activation));
  PutU32(&h, m.output_offset.size() > 0 ? kFlagOffset : 0u);
  PutU32(&h, static_cast<std::uint32_t>(m.spec.sizes.size()));
  for (int s : m.spec.sizes) PutU32(&h, static_cast<std::uint32_t>(s));
  h += m.feature_layout_hash;
  h += m.train_config_hash;
  PutU64(&h, payload.size());
  h += io::Sha256Hex(payload);
  h += io::Sha256Hex(h);
  GTOS_CHECK(h.size() == header_bytes, "header size");
  return h + payload;
}

MlpModel DecodeModel(std::string_view bytes, const std::string& where, const std::string& expected_layout_hash) {
  io::ByteReader c = io::ByteReader::ForFile(bytes, where, "model file", "write it again with gtos-trainer");
  if (c.Take(sizeof(kModelMagic), "magic") != std::string_view(kModelMagic, sizeof(kModelMagic))) {
    throw Error(where + ": not a GTOS model file (wrong magic; expected a .gtosnn written by gtos-trainer)");
  }
  const std::uint32_t version = c.Get<std::uint32_t>("format version");
  if (version != 1 && version != kModelFormatVersion) {
    throw Error(where + ": model format version " + std::to_string(version) + ", this build reads versions 1 to " +
                std::to_string(kModelFormatVersion) + " (retrain with this gtos-trainer)");
  }
  const std::uint32_t header_bytes = c.Get<std::uint32_t>("header size");
  if (header_bytes < 8 + 4 * 4 + 4 * 2 + 4 * kHashHex + 8 || header_bytes > 1 << 16) {
    throw Error(where + ": corrupt model file (header size " + std::to_string(header_bytes) + ")");
  }
  if (bytes.size() < header_bytes) {
    throw Error(where + ": truncated model file (" + std::to_string(bytes.size()) + " bytes, header alone is " +
                std::to_string(header_bytes) + "); write it again with gtos-trainer");
  }
  const std::string_view header = bytes.substr(0, header_bytes);
  if (io::Sha256Hex(header.substr(0, header_bytes - kHashHex)) != header.substr(header_bytes - kHashHex)) {
    throw Error(where + ": corrupt model file (header SHA-256 mismatch)");
  }
  MlpModel m;
  const std::uint32_t act = c.Get<std::uint32_t>("activation");
  if (act > static_cast<std::uint32_t>(Activation::kLinear)) {
    throw Error(where + ": corrupt model file (activation code " + std::to_string(act) + ")");
  }
  m.spec.activation = static_cast<Activation>(act);
  const std::uint32_t flags = version >= 2 ? c.Get<std::uint32_t>("flags") : 0u;
  if ((flags & ~kFlagOffset) != 0) throw Error(where + ": corrupt model file (flags " + std::to_string(flags) + ")");
  const bool has_offset = (flags & kFlagOffset) != 0;
  const std::uint32_t n_sizes = c.Get<std::uint32_t>("layer count");
  if (n_sizes < 2 || n_sizes > 64) throw Error(where + ": corrupt model file (" + std::to_string(n_sizes) + " layer sizes)");
  m.spec.sizes.clear();
  for (std::uint32_t i = 0; i < n_sizes; ++i) m.spec.sizes.push_back(static_cast<int>(c.Get<std::uint32_t>("layer sizes")));
  try {
    m.spec.Validate();
  } catch (const Error& e) {
    throw Error(where + ": corrupt model file (" + e.what() + ")");
  }
  m.feature_layout_hash = std::string(c.Take(kHashHex, "feature layout hash"));
  m.train_config_hash = std::string(c.Take(kHashHex, "training config hash"));
  const std::uint64_t payload_bytes = c.Get<std::uint64_t>("payload size");
  const std::string payload_sha(c.Take(kHashHex, "payload SHA-256"));
  c.Take(kHashHex, "header SHA-256");
  if (c.pos() != header_bytes || payload_bytes != PayloadBytes(m.spec, has_offset) ||
      (has_offset && m.spec.outputs() != 1)) {
    throw Error(where + ": corrupt model file (header fields do not add up to its sizes)");
  }
  if (bytes.size() != header_bytes + payload_bytes) {
    throw Error(where + (bytes.size() < header_bytes + payload_bytes ? ": truncated model file (" : ": corrupt model file (") +
                std::to_string(bytes.size()) + " bytes, expected " + std::to_string(header_bytes + payload_bytes) +
                "); write it again with gtos-trainer");
  }
  if (io::Sha256Hex(bytes.substr(header_bytes)) != payload_sha) {
    throw Error(where + ": corrupt model file (payload SHA-256 mismatch)");
  }
  const int in = m.spec.inputs();
  m.standardizer = Standardizer::Identity(in);
  c.GetArray(m.standardizer.mean.data(), static_cast<std::size_t>(in), "standardization");
  c.GetArray(m.standardizer.scale.data(), static_cast<std::size_t>(in), "standardization");
  if (has_offset) {
    m.output_offset.resize(in);
    c.GetArray(m.output_offset.data(), static_cast<std::size_t>(in), "output offset");
  }
  const ParamLayout layout(m.spec);
  m.params = Eigen::VectorXf::Zero(layout.size());
  for (int l = 0; l < m.spec.num_layers(); ++l) {
    const Eigen::Index li = m.spec.sizes[static_cast<std::size_t>(l)], lo = m.spec.sizes[static_cast<std::size_t>(l) + 1];
    c.GetArray(m.params.data() + layout.weights(l), static_cast<std::size_t>(lo * li), "weights");
    c.GetArray(m.params.data() + layout.bias(l), static_cast<std::size_t>(lo), "weights");
  }
  if (!m.params.allFinite() || !m.output_offset.allFinite() || !m.standardizer.mean.allFinite() || !m.standardizer.scale.allFinite() ||
      (m.standardizer.scale.array() <= 0.0f).any()) {
    throw Error(where + ": corrupt model file (non-finite weights or non-positive scales)");
  }
  if (!expected_layout_hash.empty() && m.feature_layout_hash != expected_layout_hash) {
    throw Error(where + ": feature layout mismatch: the model was trained on features with layout hash " +
                m.feature_layout_hash.substr(0, 12) + "…, these features have " + expected_layout_hash.substr(0, 12) +
                "… (retrain on a dataset of this layout)");
  }
  return m;
}

std::string SaveModel(const std::filesystem::path& path, const MlpModel& model) {
  const std::string bytes = EncodeModel(model);
  io::WriteFileAtomic(path, bytes);
  return io::Sha256Hex(bytes);
}

MlpModel LoadModel(const std::filesystem::path& path, const std::string& expected_layout_hash) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(path.string() + ": cannot open the model file (train one with gtos-trainer)");
  }
  // A regular file only (a FIFO does not block), at most 4 GiB.
  const std::string bytes = ReadRegularFile(path, "model file", std::size_t{4} << 30);
  return DecodeModel(bytes, path.string(), expected_layout_hash);
}

Predictor::Predictor(const MlpModel& model, int max_rows)
    : model_(model), layout_(model.spec), x_(model.spec.inputs(), max_rows), ws_(model.spec, max_rows) {
  GTOS_CHECK(max_rows >= 1, "max_rows must be positive");
}

void Predictor::Predict(const float* features, int rows, float* out) {
  GTOS_CHECK(rows >= 0 && rows <= x_.cols(), "more rows than the predictor was built for");
  const int in = model_.spec.inputs(), outs = model_.spec.outputs();
  for (int r = 0; r < rows; ++r) model_.standardizer.Apply(features + static_cast<std::ptrdiff_t>(r) * in, x_.col(r).data());
  ForwardChunk<float>(model_.spec, layout_, model_.params.data(), x_, 0, rows, &ws_);
  // act.back() is (outputs x rows) column-major = rows x outputs row-major.
  std::memcpy(out, ws_.act.back().data(), static_cast<std::size_t>(rows) * outs * sizeof(float));
  if (model_.output_offset.size() > 0) {  // outs == 1
    for (int r = 0; r < rows; ++r) {
      const Eigen::Map<const Eigen::VectorXf> x(features + static_cast<std::ptrdiff_t>(r) * in, in);
      out[r] += model_.output_offset.dot(x);
    }
  }
}

}  // namespace gtos::nn
