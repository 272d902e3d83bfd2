# drivers/canopen: CAN transport (SocketCAN + in-process bus), CANopen/CiA 402 protocol,
# simulated CiA 402 drive, CANopen master (hal::JointBus) and the registry factories.
set(ATT_CANOPEN_CORE_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/can_transport.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/inproc_bus.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/socketcan.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/cia402_sim_drive.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/master.cpp
    CACHE INTERNAL "att_canopen sources without the config-based factory (for static test binaries)")

att_library(att_canopen
  SOURCES ${ATT_CANOPEN_CORE_SOURCES} factory.cpp
  DEPS att_hal att_config_canopen Threads::Threads)

att_test(canopen_protocol_test SOURCES protocol_test.cpp DEPS att_canopen LABELS canopen TIMEOUT 60)
att_test(canopen_transport_test SOURCES inproc_bus_test.cpp socketcan_test.cpp DEPS att_canopen LABELS canopen TIMEOUT 60)
att_test(canopen_sim_drive_test SOURCES cia402_sim_drive_test.cpp DEPS att_canopen LABELS canopen TIMEOUT 60)
att_test(canopen_master_test SOURCES master_test.cpp DEPS att_canopen LABELS canopen TIMEOUT 120)
