# Optimizers and population sets (issue 5): CMA-ES, MO-CMA-ES, box transform, exact JSON state,
# Pareto utilities, k-DPP sampling, the genome archive. The only TU with a dynamic
# SelfAdjointEigenSolver is linalg.cc (≈10 s of compile time per TU that instantiates it).
add_library(gtos_opt STATIC
  archive.cc
  bounds.cc
  cmaes.cc
  dpp.cc
  exact_json.cc
  linalg.cc
  mo_cmaes.cc
  pareto.cc
)
target_link_libraries(gtos_opt PUBLIC gtos_core Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
# g++ 12 with -march=native (AVX-512) reports "'__Y' may be used uninitialized" inside Eigen's
# GEMM/GEMV kernels (avx512fintrin.h), a known false positive (GCC PR 105593, fixed in 13).
set(GTOS_OPT_EIGEN_WARNING_FIX
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized>
  CACHE INTERNAL "")
target_compile_options(gtos_opt PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
