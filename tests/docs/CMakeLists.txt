# Every reference to the design points into the repository (docs/), and the check can fail.
add_test(NAME docs.references COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/doc_refs_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.references PROPERTIES TIMEOUT 120 LABELS "docs")
