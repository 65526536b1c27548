add_library(gtos_core STATIC
  csv.cc
  error.cc
  file.cc
  install_dirs.cc
  process.cc
  random.cc
)
target_include_directories(gtos_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gtos_core PUBLIC gtos_options)
target_compile_definitions(gtos_core PUBLIC GTOS_VERSION="${PROJECT_VERSION}")
# DefaultDeployDir() (install_dirs.h): the installed data folder relative to the installed
# programs, else the source tree's deploy/ (programs run from the build tree).
file(RELATIVE_PATH _gtos_data_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/gtos)
set_source_files_properties(install_dirs.cc PROPERTIES COMPILE_DEFINITIONS
  "GTOS_INSTALLED_DATA_FROM_BIN=\"${_gtos_data_from_bin}\";GTOS_SOURCE_DEPLOY_DIR=\"${GTOS_DEPLOY_DIR}\"")

# The strict-YAML reader every YAML file goes through (strict_yaml.h). Its own target so that
# only the areas that read YAML (track, sim, planner, config) link yaml-cpp.
add_library(gtos_yaml STATIC strict_yaml.cc)
target_link_libraries(gtos_yaml PUBLIC gtos_core yaml-cpp PRIVATE gtos_options)
