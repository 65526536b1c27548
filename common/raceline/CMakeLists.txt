# SuiteSparse 5.12 ships no CMake config and no .pc file: find CHOLMOD by hand and wrap it in an
# imported interface target (Eigen's CholmodSupport links against the same libraries).
find_path(GTOS_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(GTOS_CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(GTOS_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
find_library(GTOS_LDL_LIBRARY ldl REQUIRED)
find_library(GTOS_AMD_LIBRARY amd REQUIRED)
if(NOT TARGET gtos_suitesparse)
  add_library(gtos_suitesparse INTERFACE IMPORTED GLOBAL)
  target_include_directories(gtos_suitesparse INTERFACE ${GTOS_CHOLMOD_INCLUDE_DIR})
  target_link_libraries(gtos_suitesparse INTERFACE ${GTOS_CHOLMOD_LIBRARY} ${GTOS_LDL_LIBRARY}
    ${GTOS_AMD_LIBRARY} ${GTOS_SUITESPARSECONFIG_LIBRARY})
endif()

add_library(gtos_raceline STATIC
  clearance.cc
  closed_spline.cc
  min_curvature.cc
  sparse_qp.cc
  velocity_profile.cc
)
target_link_libraries(gtos_raceline PUBLIC gtos_track gtos_sim gtos_core Eigen3::Eigen
  PRIVATE gtos_suitesparse gtos_io)
