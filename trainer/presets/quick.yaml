# gtos-trainer settings for the quick preset's dataset (deploy/presets/quick.yaml: 25 trees,
# ~3,300 rows). The paper's network and optimizer (the defaults: 40→2048→1 leaky ReLU, L1, Adam
# lr 0.005, ReduceLROnPlateau patience 10, batch 1024); only the budget differs: on so small a
# dataset the validation loss bottoms out within ~50 epochs and the plateau scheduler has
# taken the rate below 1e-8 by epoch ~100, so training stops 50 epochs after the best one.
#   build/bin/gtos-trainer --dataset runs/quick --out runs/quick --config trainer/presets/quick.yaml
train:
  epochs: 300
  early_stop_patience: 50
