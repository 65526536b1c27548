# The tiny pipeline of the golden-hash test (tests/golden/pipeline_hashes.sh): the config of
# tests/dds/pipeline_test.sh, every stage in a few seconds. Its outputs' SHA-256s are
# tests/data/pipeline_hashes.txt.
run: {seed: 5, track: Spielberg}
synthesize: {generations: 2, population: 12, scenarios: 3, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 2, d_near: 3.0}
enumerate: {segments: 3, horizon_s: 4.5, lidar_hz: 10.0}
train: {epochs: 20, hidden: [64]}
race: {lines: 1}
single: {trials: 1, egos: 1, ppo_steps: 7000, ppo_modes: discrete}
