# att_config_daemon: the daemon's own config sections (geometry, realtime, socket, queues).
att_library(att_config_daemon SOURCES ${CMAKE_CURRENT_LIST_DIR}/daemon.cpp DEPS att_config att_hal)
