# The DDS contract. idlc (cyclonedds-tools) generates C sources at build time; they are compiled
# once into gtos_idl, which every process that talks on the bus links.
idlc_generate(TARGET gtos_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/gtos.idl)
add_library(gtos_idl STATIC)
target_link_libraries(gtos_idl PUBLIC gtos_idl_gen CycloneDDS::ddsc)
set_target_properties(gtos_idl PROPERTIES LINKER_LANGUAGE C)
