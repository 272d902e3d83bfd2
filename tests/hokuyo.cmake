# Real recorded scans through the whole chain: bag -> SCIP emulator (TCP) -> hokuyo
# driver -> leg detector -> tracker.
att_test(hokuyo_replay_chain_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/hokuyo/replay_chain_test.cpp
  DEPS att_scip_emu_sources att_hokuyo att_replay att_core_people att_core_tracking att_sim TIMEOUT 180)
