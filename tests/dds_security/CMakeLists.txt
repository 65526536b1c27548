# Deployment tests: the Cyclone XML configs of deploy/dds/, DDS Security made by
# deploy/security/make-security.sh, and two "hosts" in network namespaces (deploy/netns/).
# They drive gtos_dds_probe, a tiny program with its own IDL (not the GTOS contract in idl/).
idlc_generate(TARGET gtos_probe_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/probe.idl)
add_executable(gtos_dds_probe probe.cc)
target_link_libraries(gtos_dds_probe PRIVATE gtos_probe_idl_gen CycloneDDS::ddsc gtos_options)

set(GTOS_PROBE $<TARGET_FILE:gtos_dds_probe>)
# Debian installs the security plugins off the default library path; the configs name them by
# directory through GTOS_DDS_SECURITY_LIBDIR (default: Debian's location).
if(TARGET CycloneDDS::dds_security_auth)
  set(GTOS_DDS_PLUGIN_DIR $<TARGET_FILE_DIR:CycloneDDS::dds_security_auth>)
else()
  set(GTOS_DDS_PLUGIN_DIR "")
endif()
set(SKIP 77)  # what the scripts return when the machine cannot run them

add_test(NAME dds_security.configs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_configs.sh ${GTOS_PROBE} ${GTOS_DEPLOY_DIR})
set_tests_properties(dds_security.configs PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE ${SKIP}
  LABELS "dds;deploy")

add_test(NAME dds_security.access
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/access_test.sh ${GTOS_PROBE} ${GTOS_DEPLOY_DIR} ${GTOS_DDS_PLUGIN_DIR})
set_tests_properties(dds_security.access PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE ${SKIP}
  LABELS "dds;deploy;security")

add_test(NAME dds_security.netns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh ${GTOS_PROBE} ${GTOS_DEPLOY_DIR})
set_tests_properties(dds_security.netns PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE ${SKIP}
  LABELS "dds;deploy;netns" RUN_SERIAL TRUE)
