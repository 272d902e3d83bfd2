# config: the schema reader (yaml-cpp) and the shipped YAML files.
att_library(att_config SOURCES src/reader.cpp DEPS yaml-cpp)
att_test(config_reader_test SOURCES src/reader_test.cpp DEPS att_config)
install(FILES attentiond.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/attentiond OPTIONAL)
