#include "common/rl/policy_file.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/core/error.h"
#include "common/io/json_file.h"
#include "common/io/bytes.h"
#include "common/core/file.h"
#include "common/io/atomic_file.h"
#include "common/io/sha256.h"

namespace gtos::rl {
namespace {

static_assert(std::endian::native == std::endian::little, "the policy file is little endian");

constexpr std::size_t kHashHex = 64;
constexpr std::uint32_t kFlagNormObs = 1;
constexpr std::uint32_t kMaxHidden = 8;

void PutU32(std::string* out, std::uint32_t v) { out->append(reinterpret_cast<const char*>(&v), 4); }
void PutU64(std::string* out, std::uint64_t v) { out->append(reinterpret_cast<const char*>(&v), 8); }
void PutF32(std::string* out, float v) { out->append(reinterpret_cast<const char*>(&v), 4); }
void PutFloats(std::string* out, const float* p, Eigen::Index n) {
  out->append(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n) * sizeof(float));
}

void PutNetwork(std::string* p, const nn::MlpSpec& spec, const nn::ParamLayout& layout, const float* params) {
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    PutFloats(p, params + layout.weights(l), out * in);
    PutFloats(p, params + layout.bias(l), out);
  }
}

void GetNetwork(io::ByteReader* c, const nn::MlpSpec& spec, const nn::ParamLayout& layout, float* params) {
  for (int l = 0; l < spec.num_layers(); ++l) {
    const Eigen::Index in = spec.sizes[static_cast<std::size_t>(l)], out = spec.sizes[static_cast<std::size_t>(l) + 1];
    c->GetArray(params + layout.weights(l), static_cast<std::size_t>(out * in), "weights");
    c->GetArray(params + layout.bias(l), static_cast<std::size_t>(out), "weights");
  }
}

std::uint64_t PayloadBytes(const PolicyShape& s, bool norm) {
  const PolicyLayout layout(s);
  const bool cont = s.kind == PolicyKind::kContinuous;
  const std::uint64_t values = static_cast<std::uint64_t>(layout.actor().num_values() + layout.critic().num_values()) +
                               (norm ? 2u * static_cast<std::uint64_t>(s.obs_dim) : 0u) +
                               (cont ? 3u * static_cast<std::uint64_t>(s.head) : 0u);
  return values * sizeof(float);
}

}  // namespace

std::string EncodePolicy(const PolicyModel& m) {
  m.shape.Validate();
  const PolicyLayout layout(m.shape);
  const bool cont = m.shape.kind == PolicyKind::kContinuous;
  GTOS_CHECK(m.params.size() == layout.size(), "policy parameter vector size differs from the layout");
  GTOS_CHECK(!m.normalize_obs || (m.obs_mean.size() == m.shape.obs_dim && m.obs_scale.size() == m.shape.obs_dim),
             "observation normalization size");
  GTOS_CHECK(!cont || (static_cast<int>(m.action_low.size()) == m.shape.head && m.action_high.size() == m.action_low.size()),
             "action box size");
  GTOS_CHECK(m.shape.hidden.size() <= kMaxHidden, "too many hidden layers");
  std::string payload;
  if (m.normalize_obs) {
    PutFloats(&payload, m.obs_mean.data(), m.obs_mean.size());
    PutFloats(&payload, m.obs_scale.data(), m.obs_scale.size());
  }
  if (cont) {
    PutFloats(&payload, m.action_low.data(), m.shape.head);
    PutFloats(&payload, m.action_high.data(), m.shape.head);
  }
  PutNetwork(&payload, layout.actor_spec(), layout.actor(), m.params.data() + layout.actor_offset());
  PutNetwork(&payload, layout.critic_spec(), layout.critic(), m.params.data() + layout.critic_offset());
  if (cont) PutFloats(&payload, m.params.data() + layout.log_std_offset(), m.shape.head);
  const std::string meta = nlohmann::json{{"env", m.env}, {"training", m.training}}.dump();

  std::string h(kPolicyMagic, sizeof(kPolicyMagic));
  PutU32(&h, kPolicyFormatVersion);
  // magic, version, header size, kind, activation, obs, head, hidden count, widths, flags, clip,
  // metadata size, metadata, payload size, two hashes.
  const std::size_t header_bytes = 8 + 7 * 4 + 4 * m.shape.hidden.size() + 4 + 4 + 8 + meta.size() + 8 + 2 * kHashHex;
  PutU32(&h, static_cast<std::uint32_t>(header_bytes));
  PutU32(&h, static_cast<std::uint32_t>(m.shape.kind));
  PutU32(&h, static_cast<std::uint32_t>(m.shape.activation));
  PutU32(&h, static_cast<std::uint32_t>(m.shape.obs_dim));
  PutU32(&h, static_cast<std::uint32_t>(m.shape.head));
  PutU32(&h, static_cast<std::uint32_t>(m.shape.hidden.size()));
  for (int w : m.shape.hidden) PutU32(&h, static_cast<std::uint32_t>(w));
  PutU32(&h, m.normalize_obs ? kFlagNormObs : 0u);
  PutF32(&h, m.obs_clip);
  PutU64(&h, meta.size());
  h += meta;
  PutU64(&h, payload.size());
  h += io::Sha256Hex(payload);
  h += io::Sha256Hex(h);
  GTOS_CHECK(h.size() == header_bytes, "policy header size");
  return h + payload;
}

PolicyModel DecodePolicy(std::string_view bytes, const std::string& where) {
  io::ByteReader c = io::ByteReader::ForFile(bytes, where, "policy file", "train it again with gtos-trainer ppo");
  if (c.Take(sizeof(kPolicyMagic), "magic") != std::string_view(kPolicyMagic, sizeof(kPolicyMagic))) {
    throw Error(where + ": not a GTOS policy file (wrong magic; expected a .gtospol written by gtos-trainer ppo)");
  }
  const std::uint32_t version = c.Get<std::uint32_t>("format version");
  if (version != kPolicyFormatVersion) {
    throw Error(where + ": policy format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kPolicyFormatVersion) + " (train it again with this gtos-trainer)");
  }
  const std::uint32_t header_bytes = c.Get<std::uint32_t>("header size");
  if (header_bytes < 8 + 4 * 8 + 8 + 8 + 2 * kHashHex || header_bytes > (1u << 24)) {
    throw Error(where + ": corrupt policy file (header size " + std::to_string(header_bytes) + ")");
  }
  if (bytes.size() < header_bytes) {
    throw Error(where + ": truncated policy file (" + std::to_string(bytes.size()) + " bytes, the header alone is " +
                std::to_string(header_bytes) + "); train it again with gtos-trainer ppo");
  }
  const std::string_view header = bytes.substr(0, header_bytes);
  if (io::Sha256Hex(header.substr(0, header_bytes - kHashHex)) != header.substr(header_bytes - kHashHex)) {
    throw Error(where + ": corrupt policy file (header SHA-256 mismatch)");
  }
  PolicyModel m;
  const std::uint32_t kind = c.Get<std::uint32_t>("kind");
  const std::uint32_t act = c.Get<std::uint32_t>("activation");
  if (kind > 1 || act > static_cast<std::uint32_t>(nn::Activation::kLinear)) {
    throw Error(where + ": corrupt policy file (kind " + std::to_string(kind) + ", activation " + std::to_string(act) + ")");
  }
  m.shape.kind = static_cast<PolicyKind>(kind);
  m.shape.activation = static_cast<nn::Activation>(act);
  m.shape.obs_dim = static_cast<int>(c.Get<std::uint32_t>("observation size"));
  m.shape.head = static_cast<int>(c.Get<std::uint32_t>("head size"));
  const std::uint32_t layers = c.Get<std::uint32_t>("hidden layer count");
  if (layers < 1 || layers > kMaxHidden) throw Error(where + ": corrupt policy file (" + std::to_string(layers) + " hidden layers)");
  m.shape.hidden.clear();
  for (std::uint32_t i = 0; i < layers; ++i) m.shape.hidden.push_back(static_cast<int>(c.Get<std::uint32_t>("hidden widths")));
  try {
    m.shape.Validate();
  } catch (const Error& e) {
    throw Error(where + ": corrupt policy file (" + e.what() + ")");
  }
  const std::uint32_t flags = c.Get<std::uint32_t>("flags");
  if ((flags & ~kFlagNormObs) != 0) throw Error(where + ": corrupt policy file (flags " + std::to_string(flags) + ")");
  m.normalize_obs = (flags & kFlagNormObs) != 0;
  m.obs_clip = c.Get<float>("observation clip");
  const std::uint64_t meta_bytes = c.Get<std::uint64_t>("metadata size");
  if (meta_bytes > header_bytes) throw Error(where + ": corrupt policy file (metadata size)");
  const std::string_view meta = c.Take(static_cast<std::size_t>(meta_bytes), "metadata");
  nlohmann::json j;
  try {  // depth-limited: a policy arrives from the bus too (single.ppo results)
    j = io::ParseJsonStrict(meta, where + " (its metadata)");
  } catch (const Error& e) {
    throw Error(where + ": corrupt policy file (metadata: " + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("env") || !j.contains("training")) {
    throw Error(where + ": corrupt policy file (metadata is not the expected JSON object)");
  }
  m.env = j["env"];
  m.training = j["training"];
  const std::uint64_t payload_bytes = c.Get<std::uint64_t>("payload size");
  const std::string payload_sha(c.Take(kHashHex, "payload SHA-256"));
  c.Take(kHashHex, "header SHA-256");
  if (c.pos() != header_bytes || payload_bytes != PayloadBytes(m.shape, m.normalize_obs)) {
    throw Error(where + ": corrupt policy file (header fields do not add up to its sizes)");
  }
  if (bytes.size() != header_bytes + payload_bytes) {
    throw Error(where + (bytes.size() < header_bytes + payload_bytes ? ": truncated policy file (" : ": corrupt policy file (") +
                std::to_string(bytes.size()) + " bytes, expected " + std::to_string(header_bytes + payload_bytes) +
                "); train it again with gtos-trainer ppo");
  }
  if (io::Sha256Hex(bytes.substr(header_bytes)) != payload_sha) {
    throw Error(where + ": corrupt policy file (payload SHA-256 mismatch)");
  }
  const PolicyLayout layout(m.shape);
  const int obs = m.shape.obs_dim, k = m.shape.head;
  const bool cont = m.shape.kind == PolicyKind::kContinuous;
  if (m.normalize_obs) {
    m.obs_mean.resize(obs);
    m.obs_scale.resize(obs);
    c.GetArray(m.obs_mean.data(), static_cast<std::size_t>(obs), "observation normalization");
    c.GetArray(m.obs_scale.data(), static_cast<std::size_t>(obs), "observation normalization");
  }
  if (cont) {
    m.action_low.resize(static_cast<std::size_t>(k));
    m.action_high.resize(static_cast<std::size_t>(k));
    c.GetArray(m.action_low.data(), static_cast<std::size_t>(k), "action box");
    c.GetArray(m.action_high.data(), static_cast<std::size_t>(k), "action box");
  }
  m.params = Eigen::VectorXf::Zero(layout.size());
  GetNetwork(&c, layout.actor_spec(), layout.actor(), m.params.data() + layout.actor_offset());
  GetNetwork(&c, layout.critic_spec(), layout.critic(), m.params.data() + layout.critic_offset());
  if (cont) c.GetArray(m.params.data() + layout.log_std_offset(), static_cast<std::size_t>(k), "log_std");
  bool finite = m.params.allFinite() && m.obs_mean.allFinite() && m.obs_scale.allFinite() && std::isfinite(m.obs_clip) &&
                m.obs_clip > 0.0f && (m.obs_scale.size() == 0 || (m.obs_scale.array() > 0.0f).all());
  for (std::size_t i = 0; i < m.action_low.size(); ++i) {
    finite = finite && std::isfinite(m.action_low[i]) && std::isfinite(m.action_high[i]) && m.action_low[i] <= m.action_high[i];
  }
  if (!finite) throw Error(where + ": corrupt policy file (non-finite weights, non-positive scales or an empty action box)");
  return m;
}

std::string SavePolicy(const std::filesystem::path& path, const PolicyModel& model) {
  const std::string bytes = EncodePolicy(model);
  io::WriteFileAtomic(path, bytes);
  return io::Sha256Hex(bytes);
}

PolicyModel LoadPolicy(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(path.string() + ": cannot open the policy file (train one with gtos-trainer ppo)");
  }
  // A regular file only (a FIFO does not block), at most 1 GiB.
  const std::string bytes = ReadRegularFile(path, "policy file");
  return DecodePolicy(bytes, path.string());
}

}  // namespace gtos::rl
