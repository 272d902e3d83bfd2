# attention-train pointing (issue 5): trains the gesture-phase HMMs from simulated sequences.
target_sources(attention-train PRIVATE ${CMAKE_CURRENT_LIST_DIR}/pointing.cpp)
target_link_libraries(attention-train PRIVATE att_pointing_experiment att_core_pointing)
