// The model topic (docs/processes.md#the-model-topic-and-the-race-client): a trainer publishes a
// model file (bytes) with its sidecar JSON
// and SHA-256 under a name; race clients pull the newest version of a name from any run's
// partition. The topic is transient-local, so a client started late still gets it — for as
// long as the publishing writer lives (the trainer keeps it alive in --watch mode).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/dds/dds.h"

namespace gtos::dds {

class ModelPublisher {
 public:
  ModelPublisher(Participant* p, const std::string& run_id);
  // Publishes blob under name; version = milliseconds since the epoch (increasing per name).
  Model Publish(const std::string& name, const std::string& blob, const std::string& metrics_json);

 private:
  std::string run_id_;
  Writer<Model> writer_;
};

// Why a pulled model must not be used ("" when it may): the caller's check of what it will load.
using ModelCheck = std::function<std::string(const Model&)>;

// Waits up to timeout_s for a model of that name (in run_id's partition, or any run's when
// empty), gathers what arrives for settle_s more, and returns the newest version that passes
// its SHA-256 and `check` (skipping, not trusting, any that fails: a junk "newer version" from
// another participant does not hide the real one). Throws gtos::Error if none arrives, or none
// passes (naming why the last one failed): never returns an unverified model.
Model PullModel(Participant* p, const std::string& name, const std::string& run_id, double timeout_s,
                double settle_s = 0.5, const ModelCheck& check = {});

}  // namespace gtos::dds
