# att_config_verify: YAML binding of the visual verifier (core/verify, issue 4).
att_library(att_config_verify SOURCES ${CMAKE_CURRENT_LIST_DIR}/verify.cpp DEPS att_config att_core_verify)
