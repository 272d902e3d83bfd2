# core: pure algorithms, single-threaded, no I/O, no clocks of their own. Depends on hal.
foreach(area people tracking verify gaze pointing showing)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
