# The tiny preset: the whole pipeline in about 15 s on 2 cores, to check that an install, a
# package or a cluster works end to end (and to try the race client). Its model is far too small
# to race well: use quick for that. The same config as tests/golden/tiny.yaml, so its outputs
# have the SHA-256s of tests/data/pipeline_hashes.txt on every host (the deploy tests check them
# from installed programs).
run: {seed: 5, track: Spielberg}
synthesize: {generations: 2, population: 12, scenarios: 3, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 2, d_near: 3.0}
enumerate: {segments: 3, horizon_s: 4.5, lidar_hz: 10.0}
train: {epochs: 20, hidden: [64]}
race: {lines: 1}
single: {trials: 1, egos: 1, ppo_steps: 7000, ppo_modes: discrete}
