gtos_test(opt_test SOURCES
  cmaes_test.cc
  LIBS gtos_opt Eigen3::Eigen)
