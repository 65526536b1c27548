// gtos: the user-facing command of GTOS.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "common/core/cli_checks.h"
#include "common/core/error.h"
#include "common/jobs/job.h"
#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"GTOS: game-theoretic objective-space planning for F1TENTH head-to-head racing.\n"
               "Run `gtos <command> --help` for the options of a command."};
  app.set_version_flag("--version", std::string("gtos ") + GTOS_VERSION + " (results semantics " +
                                        std::to_string(gtos::jobs::kResultsSemanticsVersion) + ")");
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
  {
    CLI::App* sim = app.add_subcommand("sim", "Drive one car solo laps on a track with pure pursuit on its race line");
    commands.emplace_back(sim, gtos::cli::RegisterSim(sim));
  }
  {
    CLI::App* rl = app.add_subcommand("raceline", "Optimize a minimum-curvature race line with a velocity profile for a track");
    commands.emplace_back(rl, gtos::cli::RegisterRaceline(rl));
  }
  {
    CLI::App* race = app.add_subcommand("race", "One head-to-head race of two lattice-planner agents");
    commands.emplace_back(race, gtos::cli::RegisterRace(race));
    CLI::App* replay = app.add_subcommand(
        "race-replay", "Replay one start of a run's race stage: the GT and the non-GT ego, drawn, as video, as JSON");
    commands.emplace_back(replay, gtos::cli::RegisterRaceReplay(replay));
  }
  {
    CLI::App* run = app.add_subcommand("run", "The whole offline pipeline on this machine: coordinator, workers and trainer "
                                              "as processes on loopback DDS");
    commands.emplace_back(run, gtos::cli::RegisterRun(run));
  }
  {
    CLI::App* pull = app.add_subcommand("pull-model", "Fetch the newest model of a name from the DDS bus, verifying its SHA-256");
    commands.emplace_back(pull, gtos::cli::RegisterPullModel(pull));
  }
  {
    CLI::App* rep = app.add_subcommand("report", "The paper's Table 2 (and Table 1) of one or more runs, from their report files");
    commands.emplace_back(rep, gtos::cli::RegisterReport(rep));
  }
  {
    CLI::App* mon = app.add_subcommand("monitor", "Live progress of the jobs on the DDS bus and the worker list");
    commands.emplace_back(mon, gtos::cli::RegisterMonitor(mon));
  }
  if (const auto rc = gtos::cli::Parse(app, argc, argv, "gtos")) return *rc;
  try {
    for (auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const gtos::Error& e) {
    std::fprintf(stderr, "gtos: error: %s\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {  // a path that cannot be created or read
    std::fprintf(stderr, "gtos: error: %s (check the path and its permissions)\n", gtos::OneLine(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gtos: internal error: %s\n", gtos::OneLine(e.what()).c_str());
    return 70;
  }
  return 1;
}
