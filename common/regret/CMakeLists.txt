# The regret approximator's fit (paper App. C): read and check a run's regret dataset, split by
# tree, standardize, train the MLP (common/nn), evaluate against baselines, write the model
# directory. Used by the train task (gtos-trainer, or the coordinator in process).
add_library(gtos_regret STATIC fit.cc metrics.cc regret_data.cc)
target_link_libraries(gtos_regret
  PUBLIC gtos_nn gtos_config gtos_io gtos_core nlohmann_json::nlohmann_json
  PRIVATE gtos_viz gtos_options)
target_compile_options(gtos_regret PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})
