find_package(GTest REQUIRED)
include(GoogleTest)

set(GTOS_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_library(gtos_test_support STATIC support/test_paths.cc support/synthetic_track.cc)
target_include_directories(gtos_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(gtos_test_support PUBLIC
  GTOS_TEST_DATA_DIR="${GTOS_TEST_DATA}" GTOS_DEPLOY_DIR="${GTOS_DEPLOY_DIR}"
  GTOS_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
target_link_libraries(gtos_test_support PUBLIC gtos_track gtos_core GTest::gtest
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)

# Forged racer bundles (tests/objective, tests/dds/hostile_peer.cc).
add_library(gtos_test_forge STATIC support/forge_bundle.cc)
target_include_directories(gtos_test_forge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_test_forge PUBLIC gtos_io gtos_core)
# Counting allocations (support/alloc_counter.h): it replaces malloc and operator new, so only the
# allocation tests link it, each in a binary of its own.
add_library(gtos_test_alloc STATIC support/alloc_counter.cc)
target_include_directories(gtos_test_alloc PUBLIC ${PROJECT_SOURCE_DIR})

# One test binary per area of common/, mirroring its layout.
function(gtos_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} gtos_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

if(GTOS_BUILD_TESTS)
  gtos_test(core_test SOURCES core/csv_test.cc core/random_test.cc core/strict_yaml_test.cc LIBS gtos_core gtos_yaml)
  gtos_test(track_test SOURCES track/track_test.cc track/polyline_test.cc LIBS gtos_track)
  gtos_test(sim_test SOURCES sim/dynamics_test.cc sim/golden_test.cc sim/lidar_test.cc
            sim/collision_test.cc sim/world_test.cc LIBS gtos_sim gtos_control Eigen3::Eigen)
  gtos_test(control_test SOURCES control/solo_laps_test.cc LIBS gtos_control)
  add_subdirectory(cli)
  # Areas with their own tests/<area>/CMakeLists.txt (using gtos_test()).
  foreach(area io stats raceline planner opt game nn rl config objective report tasks coordinator dds dds_security layering golden hostile docs deploy)
    if(NOT area IN_LIST GTOS_SKIP_AREAS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
      add_subdirectory(${area})
    endif()
  endforeach()
endif()

if(GTOS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
