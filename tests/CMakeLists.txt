# Integration and system tests. Each area keeps its own tests/<area>.cmake.
file(GLOB _test_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _test_parts)
foreach(p ${_test_parts})
  include(${p})
endforeach()
