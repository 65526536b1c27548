# The networks of the regret approximator (issue 7) and of the PPO policies (issue 15): MLP
# forward/backward on Eigen (float32 for training and inference, double for the gradient checks),
# L1/L2 losses, PyTorch-default and orthogonal init, Adam, gradient clipping by global norm,
# Gaussian and categorical log-probabilities, ReduceLROnPlateau, feature standardization, the
# training loop on a fixed batch split over threads, and the versioned model file. Used by
# trainer/, common/rl and by the racers.
add_library(gtos_nn STATIC
  adam.cc
  grad_clip.cc
  mlp.cc
  model_file.cc
  plateau.cc
  slice_workers.cc
  standardizer.cc
  train.cc
)
target_link_libraries(gtos_nn PUBLIC gtos_io gtos_core Eigen3::Eigen Threads::Threads)
# Eigen must not thread on its own (it would with OpenMP): the batch is split over our own
# workers in a fixed order, so results do not depend on a runtime's scheduling.
# Eigen's GEMM packs its operands into blocks that it puts on the stack up to this size and
# mallocs above it; the training chunks (2048 x 64) need well under 1 MiB, so with 2 MiB a
# training step allocates nothing. PUBLIC so that every TU that instantiates the float GEMMs of
# a binary agrees (one definition).
target_compile_definitions(gtos_nn PUBLIC EIGEN_DONT_PARALLELIZE EIGEN_STACK_ALLOCATION_LIMIT=2097152)
# g++ 12 + AVX-512: false "may be used uninitialized" inside Eigen's GEMM kernels (see common/opt).
target_compile_options(gtos_nn PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
