// The policy file (.gtospol): a trained PPO policy, versioned and checksummed like the regret
// model (common/nn/model_file.h), written atomically. All integers little endian.
//
//   offset  size        field
//   0       8           magic "GTOSPOL\n"
//   8       4           u32 format version (kPolicyFormatVersion)
//   12      4           u32 header size H in bytes (everything before the payload)
//   16      4           u32 kind (0 discrete, 1 continuous)
//   20      4           u32 activation of the hidden layers (nn::Activation)
//   24      4           u32 observation size O
//   28      4           u32 head size K (actions, or action dimensions)
//   32      4           u32 number of hidden layers L, then L x u32 widths
//   ..      4           u32 flags: bit 0 = observation normalization
//   ..      4           f32 observation clip
//   ..      8           u64 metadata size J, then J bytes of JSON {"env": ..., "training": ...}
//   ..      8           u64 payload size P
//   ..      64          payload SHA-256 (hex)
//   H−64    64          header SHA-256 (hex) of bytes [0, H − 64)
//   H       P           payload, float32: obs mean[O], obs scale[O] (flag bit 0), action low[K],
//                       action high[K] (continuous), then the actor's and the critic's W
//                       (out x in, column-major) and b per layer, then log_std[K] (continuous)
// The file size is exactly H + P. Loading checks size, magic, version, header size, header
// SHA-256, the shape, the metadata JSON, payload size, payload SHA-256 and finite values; each
// failure is one line naming the file ("<file>: ...").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "common/rl/policy.h"

namespace gtos::rl {

inline constexpr char kPolicyMagic[8] = {'G', 'T', 'O', 'S', 'P', 'O', 'L', '\n'};
inline constexpr unsigned kPolicyFormatVersion = 1;

std::string EncodePolicy(const PolicyModel& model);
PolicyModel DecodePolicy(std::string_view bytes, const std::string& where);
// Atomic write; returns the file's SHA-256.
std::string SavePolicy(const std::filesystem::path& path, const PolicyModel& model);
PolicyModel LoadPolicy(const std::filesystem::path& path);

}  // namespace gtos::rl
