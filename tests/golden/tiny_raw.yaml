# Issue 13: the tiny pipeline with raw units, F^-1 over P_all, no evaluation subsets and the race-gap
# features (the behaviour before the normalized Objective Space). pipeline_hashes.sh raw checks that
# its population, dataset and model are byte for byte those of the code before issue 13
# (tests/data/pipeline_hashes_raw.txt, recorded with that code: commit a66380f, the perf branch).
run: {seed: 5, track: Spielberg}
synthesize: {generations: 2, population: 12, scenarios: 3, segment_s: 3.0, dpp_size: 2, d_near: 3.0, eval_dpp_size: 0}
enumerate: {segments: 3, horizon_s: 4.5, lidar_hz: 10.0, features: race_gap}
train: {epochs: 20, hidden: [64]}
objective: {units: raw, inverse_over: p_all}
