# Paper preset: the sizes of Zheng et al. (AAMAS 2024): generations of 100 genomes, each against
# the same 120 random (opponent theta, track section) scenarios of 8 s; Pareto front, near-optimal
# set (d_near = 0.3 in the normalized Objective Space) and disjoint DPP subsets of N = 20 (two for
# the 400 game trees, two fresh ones for the head-to-head experiment); m = 4 segments of 8 s;
# 40-s races side by side (4 decisions) on a seen and an unseen map.
#   build/bin/gtos run --preset paper --workers N      (see README.md for its cost and a cluster)
# The paper does not state its number of generations; 50 is GTOS's choice (see coordinator/README.md
# for the measured cost per generation).
run:
  seed: 1
  track: Spielberg
objective:
  units: normalized     # V / the spread of generation 0 (common/objective/space.h)
  inverse_over: p_no    # F^-1 over the near-optimal set, as the paper
synthesize:
  generations: 50
  population: 100
  scenarios: 120
  segment_s: 8.0
  gap_min_m: 3.0
  gap_max_m: 8.0
  start_speed_mps: 3.0
  tau_max_s: 10.0
  overtake_agg_bonus: 0.1
  crash_agg_bonus: 0.1
  crash_res_bonus: 1.0
  sigma0: 0.2
  ref_agg_m: -20.0
  ref_res_s: 0.0
  d_near: 0.3
  dpp_size: 20
  eval_dpp_size: 20
enumerate:
  segments: 4           # m = 4: 1 + 16 + 256 + 4,096 = 4,369 segments per tree
  step: 1.0             # epsilon = d_move
  horizon_s: 32.0       # 8-s segments
  lidar_hz: 40.0
  gap_m: 4.0
  start_speed_mps: 3.0
  cfr_plus: 1
  max_iterations: 10000
  target_nash_conv: 0.001
  max_pairs: 0          # all 20 x 20 = 400 pairs: 1,638,400 games
  features: paper
race:                   # Table 2: 20 x 20 pairings x 2 start sides x 5 start lines = 4,000 paired starts per opponent kind
  lines: 5
  sides: 2
  start: side_by_side
  lateral_m: 0.35
  decisions: 4          # the 40-s race; the tree's 3 decisions are reported from the same races
  opponents: non_gt,random,unseen
  unseen: frenet
  tracks: [Spielberg, Oschersleben]
single:                 # Table 1: each agent alone from the same starts, on every map of race.tracks
  trials: 20            # per agent and map (the paper's)
  laps: 2
  egos: 0               # lattice rows: every ego of the fresh subset (0: all), pooled
  ppo_steps: 1000000    # PPO on run.track at the paper's settings (about 1 min per mode here)
  ppo_modes: discrete,continuous
