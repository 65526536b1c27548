// The run's random streams, one per stage: every draw of a stage derives from
// DeriveSeed(run.seed, stream) and then from the task's own index, so a result does not depend on
// which thread, process or host computes it (docs/processes.md#determinism). Each stage declares
// its stream in its
// own file (common/stages/<name>.h: kSeedStream, registered as Stage::seed_stream; the registry
// refuses two stages on one stream, and `gtos-coordinator stages` lists the streams taken).
// The values are part of the outputs' identity: changing one changes every result of that stage.
#pragma once

#include <cstdint>

#include "common/core/random.h"

namespace gtos::config {

inline std::uint64_t StageSeed(std::uint64_t run_seed, std::uint64_t stream) { return DeriveSeed(run_seed, stream); }

}  // namespace gtos::config
