att_library(att_tools_common SOURCES cli.cpp proc.cpp DEPS)
