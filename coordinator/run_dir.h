// A run directory (docs/stages.md#the-run-directory) belongs to one config: config.yaml (canonical)
// and config.sha256
// are written when it is created, and a directory that holds another config is refused.
#pragma once

#include <filesystem>
#include <string>

#include "common/config/run_config.h"

namespace gtos::coord {

// Creates the run directory and writes config.yaml + config.sha256; if the directory already
// holds a config with another hash, throws gtos::Error (a run directory belongs to one config).
void PrepareRunDir(const config::RunConfig& config, const std::filesystem::path& run_dir);

// The run's id on the bus (its partition): stable across restarts of the same run directory,
// from the config hash and the directory's absolute path (common/config, shared with `gtos run`).
using config::DefaultRunId;

}  // namespace gtos::coord
