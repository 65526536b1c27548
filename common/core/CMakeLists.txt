add_library(gtos_core STATIC
  csv.cc
  error.cc
  random.cc
)
target_include_directories(gtos_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_core PUBLIC gtos_options)
target_compile_definitions(gtos_core PUBLIC GTOS_VERSION="${PROJECT_VERSION}")
