# Install rules and the Debian package (issue 27), included by the top-level CMakeLists.txt.
#
#   cmake --install build --prefix P      P/bin: gtos, gtos-coordinator, gtos-worker, gtos-trainer
#                                         P/share/gtos: tracks, agents, presets, dds, netns,
#                                           security, k8s and the prebuilt spiral table
#                                         P/lib/systemd/system: the units and their drop-in
#                                         P/etc/gtos/gtos.env (/etc/gtos/gtos.env when P is /usr)
#   bash deploy/package.sh                build-pkg/gtos_<version>_amd64.deb (CPack, DEB)
#
# The programs find the data relative to their own folder (common/core/install_dirs.h), so an
# installed tree works without the source tree. The units are written for the package's paths
# (/usr/bin, /usr/share/gtos, /etc/gtos); installed under another prefix they are rewritten to it.

set(GTOS_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/gtos)

foreach(_gtos_program gtos gtos-coordinator gtos-worker gtos-trainer)
  if(TARGET ${_gtos_program})
    install(TARGETS ${_gtos_program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

set(_gtos_deploy ${PROJECT_SOURCE_DIR}/deploy)
install(DIRECTORY ${_gtos_deploy}/tracks ${_gtos_deploy}/agents ${_gtos_deploy}/presets ${_gtos_deploy}/dds
  ${_gtos_deploy}/netns ${_gtos_deploy}/security ${_gtos_deploy}/k8s
  DESTINATION ${GTOS_INSTALL_DATADIR} USE_SOURCE_PERMISSIONS)
if(TARGET gtos_shipped_spiral_lut)
  # The spiral table the build made (common/planner/CMakeLists.txt): no cache to write at run time.
  install(DIRECTORY ${GTOS_SHIPPED_DATA_DIR}/ DESTINATION ${GTOS_INSTALL_DATADIR} FILES_MATCHING PATTERN "spiral_lut_v*.bin")
endif()
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${_gtos_deploy}/systemd/gtos.env.example
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright)

# Units, their drop-in and /etc/gtos/gtos.env, with the package's paths replaced by this
# install's (at install time: `cmake --install --prefix` and CPack's /usr both reach here).
install(CODE "set(_gtos_units_src \"${_gtos_deploy}/systemd\")
set(_gtos_units_tmp \"${CMAKE_CURRENT_BINARY_DIR}/gtos-units\")
set(_gtos_bindir \"${CMAKE_INSTALL_BINDIR}\")
set(_gtos_datadir \"${GTOS_INSTALL_DATADIR}\")
set(_gtos_sysconfdir \"${CMAKE_INSTALL_SYSCONFDIR}\")")
install(CODE [[
  set(_p "${CMAKE_INSTALL_PREFIX}")
  if(_p STREQUAL "/usr")
    set(_etc "/etc")
  else()
    set(_etc "${_p}/${_gtos_sysconfdir}")
  endif()
  string(RANDOM LENGTH 12 _r)  # one folder per install: cpack and cmake --install may run at once
  set(_gtos_units_tmp "${_gtos_units_tmp}-${_r}")
  file(GLOB _units RELATIVE "${_gtos_units_src}" "${_gtos_units_src}/*.service" "${_gtos_units_src}/*.service.d/*.conf")
  foreach(_u IN LISTS _units ITEMS gtos.env.example)
    file(READ "${_gtos_units_src}/${_u}" _text)
    string(REPLACE "/usr/bin/" "${_p}/${_gtos_bindir}/" _text "${_text}")
    string(REPLACE "/usr/share/gtos/" "${_p}/${_gtos_datadir}/" _text "${_text}")
    string(REPLACE "/etc/gtos/" "${_etc}/gtos/" _text "${_text}")
    file(WRITE "${_gtos_units_tmp}/${_u}" "${_text}")
  endforeach()
  file(GLOB _svc "${_gtos_units_tmp}/*.service")
  file(INSTALL ${_svc} DESTINATION "${_p}/lib/systemd/system")
  file(INSTALL "${_gtos_units_tmp}/gtos-.service.d" DESTINATION "${_p}/lib/systemd/system")
  file(INSTALL "${_gtos_units_tmp}/gtos.env.example" DESTINATION "${_etc}/gtos" RENAME gtos.env)
  file(REMOVE_RECURSE "${_gtos_units_tmp}")
]])

# The Debian package: bash deploy/package.sh (a build of its own, portable: GTOS_NATIVE=OFF).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gtos)
set(CPACK_PACKAGE_VENDOR "GTOS")
set(CPACK_PACKAGE_CONTACT "GTOS maintainers <maintainers@users.noreply.gtos.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Game-theoretic objective-space planning for F1TENTH racing")
set(CPACK_PACKAGE_DESCRIPTION "The GTOS programs (gtos, gtos-coordinator, gtos-worker, gtos-trainer), their\n\
shipped data (tracks, agents, presets, Cyclone DDS configs, DDS Security scripts) in\n\
/usr/share/gtos and systemd units (installed disabled) that run them as the gtos user.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# adduser: the postinst makes the gtos system user.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gtos-deb/conffiles "/etc/gtos/gtos.env\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_BINARY_DIR}/gtos-deb/conffiles
  ${_gtos_deploy}/debian/postinst ${_gtos_deploy}/debian/prerm ${_gtos_deploy}/debian/postrm)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
include(CPack)
