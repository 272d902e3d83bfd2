# drivers: real backends and fakes behind the hal interfaces.
foreach(area canopen sim hokuyo camera tof replay ros2msg mcap dds ros2in)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/registry.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/registry.cmake)
endif()
