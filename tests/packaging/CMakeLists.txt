# `cmake --install` into a temporary prefix, then use it as a user would: find_package(lbmpc) from
# a project outside the tree (consumer/), the installed CLI, the installed Python package and the
# installed plot script. Needs every target built (ctest runs after the build).
add_test(NAME packaging
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: it compiles the consumer, and would compete for the cores with parallel tests.
set_tests_properties(packaging PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
