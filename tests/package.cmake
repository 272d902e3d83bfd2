# The Debian package (cmake/package.cmake): built with cpack, linted, installed into a
# throwaway root, run, purged (tests/package/deb_test.sh). Heavy: it installs and strips
# every binary, so the sanitizer stages skip it.
if(NOT ATT_FUZZ)
  add_test(NAME package_deb COMMAND ${CMAKE_CURRENT_LIST_DIR}/package/deb_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_deb PROPERTIES LABELS "package;heavy" TIMEOUT 600 RUN_SERIAL ON)
endif()
