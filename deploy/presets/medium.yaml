# Medium preset (issue 17): the paper's game shape (m = 4 segments of 8 s: 4,369 segments a tree,
# 4,096 games a pair; 40-s side-by-side races, the first 8 s observing) at a size that finishes within
# 90 min on 2 cores on the slowest day measured: 64 trees (262,144 games), 8 fresh egos x 8 opponents
# per map. Measured: 38 min over DDS with f1tenth_gym at 2,550 steps/s (README "Results"); the
# host's speed drifts up to 2.2x (gym 1,165 steps/s on its slowest day: about 83 min).
# Between quick.yaml and paper.yaml in every size.
#   build/bin/gtos run --preset medium --workers 2 --run-dir runs/medium   (or gtos-coordinator run --config ...)
run:
  seed: 1
  track: Spielberg
objective:
  units: normalized     # V / the spread of generation 0 (common/objective/space.h)
  inverse_over: p_no    # F^-1 over the near-optimal set, as the paper
synthesize:
  generations: 20       # optimizer generations: 640 genomes (P_all), 15,360 8-s rollouts; P_no must
  population: 32        # hold four disjoint DPP subsets of 8 (genomes per generation, MO-CMA-ES mu)
  scenarios: 24         # scenarios per genome (the paper: 120), each genome's V a mean over 24
  segment_s: 8.0        # s per rollout (the paper's T/m)
  gap_min_m: 3.0        # opponent start gap, ahead or behind (m)
  gap_max_m: 8.0
  start_speed_mps: 3.0  # both cars start at min(this, line speed)
  tau_max_s: 10.0       # cap of one step's time to collision in f_res
  overtake_agg_bonus: 0.1
  crash_agg_bonus: 0.1
  crash_res_bonus: 1.0
  sigma0: 0.2           # initial step size, in box widths
  ref_agg_m: -20.0      # hypervolume reference in V (worst f_agg counted, m)
  ref_res_s: 0.0        # (worst f_res counted, s)
  d_near: 0.3           # P_no radius in normalized V
  dpp_size: 8           # points per DPP subset (two disjoint subsets): 8 x 8 = 64 trees
  eval_dpp_size: 8      # two more, fresh for the head-to-head races: 8 egos, 8 non-GT opponents
enumerate:
  segments: 4           # m: the paper's 4 segments, 1 + 16 + 256 + 4096 = 4,369 segments per tree
  step: 1.0             # epsilon: an action moves V by +-1 (one scale) on one axis
  horizon_s: 32.0       # T: 8-s segments, the paper's
  lidar_hz: 40.0
  gap_m: 4.0            # the second car starts this far ahead (which one: drawn per pair)
  start_speed_mps: 3.0
  cfr_plus: 1
  max_iterations: 10000
  target_nash_conv: 0.001
  start: fixed          # every tree at the race start (the leader drawn per pair): at this size
  start_s_m: 0.0        # the regret's argmax is learnable only then (trainer/README.md)
  max_pairs: 0          # all 8 x 8 pairs
  features: paper       # V histories with masks, the candidate and the opponent's last action
train:                  # the paper's network, optimizer and 2,000 epochs; stops early when the
  epochs: 2000          # validation loss has not improved for 100 epochs (epochs_run: model/regret_mlp.json)
  early_stop_patience: 100
race:                   # head-to-head online races, GT ego vs non-GT ego from the same starts
  lines: 3              # start lines per pairing and side: 8 x 8 pairings x 2 sides x 3 = 384 paired starts a cell
  sides: 2
  start: side_by_side
  lateral_m: 0.35
  decisions: 0          # enumerate.segments (the paper's race length for m); m - 1 reported too
  opponents: non_gt,random,unseen
  unseen: frenet
  tracks: [Spielberg, Oschersleben]
single:                 # Table 1: each agent alone from the same starts, on every map of race.tracks
  trials: 20            # per agent and map (the paper's)
  laps: 2
  egos: 0               # lattice rows: every ego of the fresh subset (0: all), pooled
  ppo_steps: 1000000    # PPO on run.track at the paper's settings (about 1 min per mode here)
  ppo_modes: discrete,continuous
