att_library(att_tools_common SOURCES cli.cpp proc.cpp DEPS)
att_test(tools_cli_test SOURCES cli_test.cpp DEPS att_tools_common LABELS tools)
