# attention-train objects (issue 6): the showing-gesture object database.
target_sources(attention-train PRIVATE ${CMAKE_CURRENT_LIST_DIR}/objects.cpp)
target_link_libraries(attention-train PRIVATE att_core_showing yaml-cpp)
