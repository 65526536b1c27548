#include "cli/pull.h"

#include <cstring>

#include "common/core/error.h"
#include "common/dds/dds.h"
#include "common/io/json_file.h"
#include "common/io/safe_path.h"
#include "common/io/sha256.h"
#include "common/nn/model_file.h"
#include "common/objective/racer_bundle.h"

namespace gtos::cli {

std::string WhyNotLoadable(const dds::Model& m, const PullSpec& spec) {
  const std::string where = "model '" + io::PrintableName(m.name) + "' (pulled)";
  if (m.blob.size() > kMaxPulledBytes) {
    return std::to_string(m.blob.size()) + " bytes, more than the " + std::to_string(kMaxPulledBytes >> 20) +
           " MiB a model file may have";
  }
  if (!spec.sha256.empty() && io::Sha256Hex(m.blob) != spec.sha256) return "not the file of --sha256 " + spec.sha256;
  if (m.metrics.size() > kMaxPulledSidecarBytes) {
    return "its sidecar is " + std::to_string(m.metrics.size()) + " bytes, more than the " +
           std::to_string(kMaxPulledSidecarBytes >> 10) + " KiB a model's metrics may have";
  }
  try {
    if (!m.metrics.empty() && !io::ParseJsonStrict(m.metrics, where + " sidecar").is_object()) {
      return "its sidecar is not a JSON object";
    }
    const bool racer = m.blob.size() >= 8 && std::memcmp(m.blob.data(), objective::kRacerMagic, 8) == 0;
    const bool model = m.blob.size() >= 8 && std::memcmp(m.blob.data(), nn::kModelMagic, 8) == 0;
    if (racer) {
      objective::DecodeRacerBundle(m.blob, where);
    } else if (model && !spec.racer_only) {
      nn::DecodeModel(m.blob, where, "");
    } else {
      return spec.racer_only ? "not a racer bundle (.gtosracer)"
                             : "neither a regret model file (.gtosnn) nor a racer bundle (.gtosracer)";
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

dds::Model PullChecked(const PullSpec& spec) {
  if (!spec.sha256.empty() && !io::IsSha256Hex(spec.sha256)) {
    throw Error("--sha256 '" + io::PrintableName(spec.sha256) + "': expected 64 lowercase hex digits (sha256sum of the file)");
  }
  dds::Participant p;
  return dds::PullModel(&p, spec.name, spec.run, spec.timeout_s, 0.5,
                        [&spec](const dds::Model& m) { return WhyNotLoadable(m, spec); });
}

}  // namespace gtos::cli
