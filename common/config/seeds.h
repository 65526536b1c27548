// The run's random streams, one per stage: every draw of a stage derives from
// DeriveSeed(run.seed, stream) and then from the task's own index, so a result does not depend on
// which thread, process or host computes it (DESIGN §3). The values are part of the outputs'
// identity: changing one changes every result of that stage.
#pragma once

#include <cstdint>

#include "common/core/random.h"

namespace gtos::config {

enum class StageStream : std::uint64_t {
  kSynthesize = 5,  // scenarios, optimizer, DPP subsets
  kEnumerate = 6,   // the trees' starts
  kRace = 8,        // start lines, random opponents, race seeds
  kSingle = 9,      // Table 1: trial starts, PPO seeds
};

inline std::uint64_t StageSeed(std::uint64_t run_seed, StageStream stream) {
  return DeriveSeed(run_seed, static_cast<std::uint64_t>(stream));
}

}  // namespace gtos::config
