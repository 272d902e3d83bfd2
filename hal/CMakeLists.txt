# hal: device interfaces and value types. Depends on Eigen only.
att_library(att_hal SOURCES geometry.cpp DEPS Eigen3::Eigen Threads::Threads)
att_test(hal_geometry_test SOURCES geometry_test.cpp DEPS att_hal)
