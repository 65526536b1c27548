// `gtos race --ego-racer BUNDLE | --pull NAME ...` (racer_race.cc): a run's online racer on any track.
#pragma once

#include <cstdint>
#include <string>

namespace gtos::cli {

struct RacerRaceArgs {
  std::string track, ego_racer, pull, run, pull_sha256, opp, opp_racer, render, video, json_out;
  std::string opp_planner = "lattice";  // lattice (with --opp) | frenet | pursuit
  double opp_speed_scale = 1.0, timeout_s = 30.0;
  double start_s = 0.0, lateral_m = 0.35, v0 = 3.0;
  bool ego_right = false, json = false;
  int decisions = 0;  // 0: the bundle's
  int ego_start = 0, opp_start = 0;  // which P_pf point each racer starts at
  std::uint64_t seed = 1;
};

int RunRacerRace(const RacerRaceArgs& a);

}  // namespace gtos::cli
