# config: the schema reader (yaml-cpp), per-area bindings (config/bind/<area>.cmake,
# each a library att_config_<area> with read(config::Reader&, Params&)), and the
# shipped YAML files.
att_library(att_config SOURCES src/reader.cpp DEPS yaml-cpp)
att_test(config_reader_test SOURCES src/reader_test.cpp DEPS att_config)
file(GLOB _bind_parts ${CMAKE_CURRENT_SOURCE_DIR}/bind/*.cmake)
list(SORT _bind_parts)
foreach(p ${_bind_parts})
  include(${p})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
endif()
