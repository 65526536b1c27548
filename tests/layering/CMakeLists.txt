# Roles share only common/ and idl/ (rules.txt); the test also proves the check can fail.
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(layering PROPERTIES TIMEOUT 60 LABELS "layering")
