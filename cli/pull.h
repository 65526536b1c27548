// What `gtos pull-model` and `gtos race --pull` accept from the bus (issue 25): a model is
// checked as the loader that will read it checks a file — a regret model file (.gtosnn: header,
// sizes, checksums, finite weights) or a racer bundle (.gtosracer: the same and every field's
// range) — with a size limit, a sidecar (the model's metrics) that is a JSON object of at most
// kMaxPulledSidecarBytes, and, with --sha256, exactly the file of that SHA-256. A model that
// fails is skipped (the newest one that passes is taken), and when none passes the pull is
// refused with one line saying why; nothing is written before a model passed.
#pragma once

#include <cstddef>
#include <string>

#include "common/dds/model_topic.h"

namespace gtos::cli {

inline constexpr std::size_t kMaxPulledBytes = std::size_t{1} << 30;    // the model file / bundle
inline constexpr std::size_t kMaxPulledSidecarBytes = std::size_t{1} << 20;

struct PullSpec {
  std::string name, run, sha256;  // sha256: empty, or the only blob accepted (64 hex)
  double timeout_s = 30.0;
  bool racer_only = false;        // race --pull: a racer bundle, nothing else
};

// "" when the model may be written or raced, else why not (one line, naming the model).
std::string WhyNotLoadable(const dds::Model& m, const PullSpec& spec);
// The newest model of spec.name on the bus that passes WhyNotLoadable; throws gtos::Error.
dds::Model PullChecked(const PullSpec& spec);

}  // namespace gtos::cli
