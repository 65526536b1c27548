# The DDS contract. idlc (cyclonedds-tools) generates C sources at build time. idlc_generate()
# makes an INTERFACE library whose sources every consumer would compile again, so the generated
# files are compiled here, once, into gtos_idl, which every process that talks on the bus links.
idlc_generate(TARGET gtos_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/gtos.idl)
get_target_property(_gtos_idl_sources gtos_idl_gen INTERFACE_SOURCES)
get_target_property(_gtos_idl_includes gtos_idl_gen INTERFACE_INCLUDE_DIRECTORIES)
add_library(gtos_idl STATIC ${_gtos_idl_sources})
target_include_directories(gtos_idl PUBLIC ${_gtos_idl_includes})
target_link_libraries(gtos_idl PUBLIC CycloneDDS::ddsc)
