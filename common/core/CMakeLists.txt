add_library(gtos_core STATIC
  csv.cc
  error.cc
  file.cc
  process.cc
  random.cc
)
target_include_directories(gtos_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_core PUBLIC gtos_options)
target_compile_definitions(gtos_core PUBLIC GTOS_VERSION="${PROJECT_VERSION}")

# The strict-YAML reader every YAML file goes through (strict_yaml.h). Its own target so that
# only the areas that read YAML (track, sim, planner, config) link yaml-cpp.
add_library(gtos_yaml STATIC strict_yaml.cc)
target_link_libraries(gtos_yaml PUBLIC gtos_core yaml-cpp PRIVATE gtos_options)
