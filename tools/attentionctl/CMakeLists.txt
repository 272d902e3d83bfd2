# attentionctl: command-line client of the attentiond command socket.
add_executable(attentionctl main.cpp client.cpp)
target_link_libraries(attentionctl PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(attentionctl PRIVATE ${ATT_SOURCE_ROOT})
target_compile_definitions(attentionctl PRIVATE ATT_VERSION="${PROJECT_VERSION}")
att_warnings(attentionctl)
install(TARGETS attentionctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
