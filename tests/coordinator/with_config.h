// The stages' tests call a stage's Run with a config of their own: With(config, context) is the
// context pointing at it (valid for the full expression that uses it).
#pragma once

#include "common/config/run_config.h"
#include "coordinator/stage.h"

namespace gtos::coord {

inline StageContext With(const config::RunConfig& config, StageContext c) {
  c.config = &config;
  return c;
}

}  // namespace gtos::coord
