# attention-sim: renders a scenario to files for inspection (issue 3).
add_executable(attention-sim main.cpp)
target_link_libraries(attention-sim PRIVATE att_sim att_tools_common opencv_core opencv_imgproc opencv_imgcodecs)
att_warnings(attention-sim)
install(TARGETS attention-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
