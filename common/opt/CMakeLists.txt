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
