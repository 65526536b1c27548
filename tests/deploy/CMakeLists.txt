# Launching a cluster for real (issue 27): the install, the Debian package, a fresh Debian host
# made with debootstrap, the container image and the README's race client, with the installed
# programs (deploy_test.sh). Label `deploy`; the root (debootstrap) and the package are fixtures
# of the host and container tests. They need root, debootstrap and podman
# (bash deploy/setup.sh --deploy-tests) and skip (77) saying why where the machine cannot.
# COST: started first, so that their downloads overlap the CPU-bound tests. The host and the
# container test share the apt archive cache (WORK/archives), one at a time: the second
# downloads nothing.
if(TARGET gtos AND TARGET gtos-coordinator AND TARGET gtos-worker AND TARGET gtos-trainer)
  set(_work ${CMAKE_BINARY_DIR}/deploy-test)
  set(_script ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh)
  foreach(c install package root host container race-client)
    string(REPLACE "-" "_" _name ${c})
    add_test(NAME deploy.${_name} COMMAND bash ${_script} ${c} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${_work})
    set_tests_properties(deploy.${_name} PROPERTIES LABELS "deploy" SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
  set_tests_properties(deploy.root PROPERTIES FIXTURES_SETUP gtos_debian_root TIMEOUT 1000 COST 1000)
  set_tests_properties(deploy.package PROPERTIES FIXTURES_SETUP gtos_deb COST 900)
  set_tests_properties(deploy.host PROPERTIES FIXTURES_REQUIRED "gtos_debian_root;gtos_deb" COST 800
    RESOURCE_LOCK gtos_apt_archives)
  set_tests_properties(deploy.container PROPERTIES FIXTURES_REQUIRED "gtos_debian_root;gtos_deb" COST 700
    RESOURCE_LOCK gtos_apt_archives)
  set_tests_properties(deploy.install PROPERTIES COST 600)
  set_tests_properties(deploy.race_client PROPERTIES COST 500)
endif()
