# Statistics for the experiments (docs/method.md#the-experiments): descriptive statistics, Student-t
# distribution via Eigen::betainc, the paired t-test of GT vs non-GT win rates.
add_library(gtos_stats STATIC
  ttest.cc
)
target_link_libraries(gtos_stats PUBLIC gtos_core PRIVATE Eigen3::Eigen)
