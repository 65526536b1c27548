// torch.optim.lr_scheduler.ReduceLROnPlateau, mode "min", step for step (PyTorch 1.12–2.8):
//   step(metric):
//     if metric < best·(1 − threshold)    (threshold_mode "rel"; "abs": metric < best − threshold)
//       best = metric; num_bad_epochs = 0
//     else num_bad_epochs += 1
//     if cooldown_counter > 0: cooldown_counter −= 1; num_bad_epochs = 0
//     if num_bad_epochs > patience:
//       new_lr = max(lr·factor, min_lr); if lr − new_lr > eps: lr = new_lr
//       cooldown_counter = cooldown; num_bad_epochs = 0
// best starts at +inf, so the first finite metric is always an improvement; a NaN metric is
// never one. With patience 10 the rate drops on the 11th epoch in a row without improvement.
#pragma once

namespace gtos::nn {

struct PlateauOptions {
  double factor = 0.1;
  int patience = 10;
  double threshold = 1e-4;
  bool relative = true;  // threshold_mode "rel" (true) or "abs"
  int cooldown = 0;
  double min_lr = 0.0;
  double eps = 1e-8;
  bool operator==(const PlateauOptions&) const = default;
};

class ReduceLrOnPlateau {
 public:
  ReduceLrOnPlateau(PlateauOptions options, double initial_lr);

  // One epoch's metric; returns the learning rate for the next epoch.
  double Step(double metric);

  double lr() const { return lr_; }
  double best() const { return best_; }
  int num_bad_epochs() const { return num_bad_epochs_; }
  int cooldown_counter() const { return cooldown_counter_; }
  int last_epoch() const { return last_epoch_; }
  bool IsBetter(double metric) const;  // than best(), by the threshold rule

 private:
  PlateauOptions options_;
  double lr_;
  double best_;
  int num_bad_epochs_ = 0;
  int cooldown_counter_ = 0;
  int last_epoch_ = 0;
};

}  // namespace gtos::nn
