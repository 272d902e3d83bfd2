# att_drivers_registry: the one driver registry (names -> factories). Links whichever
# driver libraries exist in this tree and tells the code which ones with ATT_HAVE_<X>.
att_library(att_drivers_registry SOURCES ${CMAKE_CURRENT_LIST_DIR}/registry.cpp DEPS att_hal att_config Threads::Threads)
foreach(_drv sim:att_sim canopen:att_canopen hokuyo:att_hokuyo camera:att_camera tof:att_tof replay:att_replay
     ros2in:att_ros2in)
  string(REPLACE ":" ";" _pair ${_drv})
  list(GET _pair 0 _name)
  list(GET _pair 1 _lib)
  if(TARGET ${_lib})
    string(TOUPPER ${_name} _up)
    target_link_libraries(att_drivers_registry PUBLIC ${_lib})
    target_compile_definitions(att_drivers_registry PRIVATE ATT_HAVE_${_up}=1)
  endif()
endforeach()
