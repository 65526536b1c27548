// Subcommands of the `gtos` executable. Each registers its options on the CLI11 app and runs
// when selected; errors are gtos::Error exceptions, reported by main.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace gtos::cli {

// Registers `gtos sim`; returns the function that runs it after parsing.
std::function<int()> RegisterSim(CLI::App* app);
// Registers `gtos raceline` (minimum-curvature race line of a track).
std::function<int()> RegisterRaceline(CLI::App* app);

}  // namespace gtos::cli
