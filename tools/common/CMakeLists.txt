att_library(att_tools_common SOURCES cli.cpp proc.cpp DEPS nlohmann_json::nlohmann_json)
att_test(tools_cli_test SOURCES cli_test.cpp DEPS att_tools_common LABELS tools)
