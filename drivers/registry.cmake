# att_drivers_registry: the one driver registry (names -> factories). Links whichever
# driver libraries exist in this tree and tells the code which ones with ATT_HAVE_<X>.
att_library(att_drivers_registry SOURCES ${CMAKE_CURRENT_LIST_DIR}/registry.cpp DEPS att_hal att_config Threads::Threads)
