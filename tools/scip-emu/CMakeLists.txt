add_executable(attention-scip-emu main.cpp)
target_link_libraries(attention-scip-emu PRIVATE att_hokuyo)
att_warnings(attention-scip-emu)
install(TARGETS attention-scip-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
