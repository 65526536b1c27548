gtos_test(opt_test SOURCES
  archive_test.cc
  cmaes_test.cc
  dpp_test.cc
  mo_cmaes_test.cc
  pareto_test.cc
  LIBS gtos_opt Eigen3::Eigen)
target_compile_options(opt_test PRIVATE ${GTOS_OPT_EIGEN_WARNING_FIX})  # see common/opt
