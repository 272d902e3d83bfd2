# drivers/mcap: MCAP writer and reader from the specification (issue 19), chunks in
# lz4 (frame) or zstd from Debian's liblz4-dev / libzstd-dev, CRC-32 from zlib1g-dev
# (tools/setup.d/mcap.list).
find_path(ATT_MCAP_LZ4_INCLUDE lz4frame.h REQUIRED)
find_library(ATT_MCAP_LZ4_LIB lz4 REQUIRED)
find_path(ATT_MCAP_ZSTD_INCLUDE zstd.h REQUIRED)
find_library(ATT_MCAP_ZSTD_LIB zstd REQUIRED)
find_package(ZLIB REQUIRED)  # crc32
att_library(att_mcap SOURCES writer.cpp reader.cpp compress.cpp)
target_include_directories(att_mcap PRIVATE ${ATT_MCAP_LZ4_INCLUDE} ${ATT_MCAP_ZSTD_INCLUDE})
target_link_libraries(att_mcap PRIVATE ${ATT_MCAP_LZ4_LIB} ${ATT_MCAP_ZSTD_LIB} ZLIB::ZLIB)
att_test(mcap_test SOURCES mcap_test.cpp DEPS att_mcap att_ros2msg LABELS mcap)
