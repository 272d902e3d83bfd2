# Hokuyo SCIP 2.0: pure protocol (scip), transports, the driver, and the emulator.
att_library(att_hokuyo
  SOURCES scip.cpp byte_stream.cpp hokuyo_laser.cpp scip_emulator.cpp emulator_server.cpp factory.cpp
  DEPS att_hal att_config Threads::Threads)
att_test(hokuyo_scip_test SOURCES scip_test.cpp DEPS att_hokuyo)
att_test(hokuyo_laser_test SOURCES hokuyo_laser_test.cpp DEPS att_hokuyo TIMEOUT 120)
