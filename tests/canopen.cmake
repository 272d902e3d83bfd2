# tests/canopen.cmake: the qemu SocketCAN test of the CANopen driver.
# canopen_vm_test is the CANopen master + simulated drives over real SocketCAN, linked
# statically (glibc's libc.a from libc6-dev) from the same drivers/canopen sources, so it
# runs in a busybox initramfs under Debian's kernel in qemu (see tests/qemu/).
if(NOT ATT_CANOPEN_CORE_SOURCES)
  message(FATAL_ERROR "tests/canopen.cmake: drivers/canopen did not define ATT_CANOPEN_CORE_SOURCES")
endif()
# A static binary cannot carry the sanitizer runtimes (gcc refuses -static with
# -fsanitize=address): sanitizer builds leave this test to the plain ci build.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "canopen_qemu_vcan: not built with sanitizers (static guest binary); see the ci preset")
  return()
endif()
add_executable(canopen_vm_test
  ${ATT_SOURCE_ROOT}/tests/qemu/canopen_vm_test.cpp
  ${ATT_CANOPEN_CORE_SOURCES}
  ${ATT_SOURCE_ROOT}/hal/geometry.cpp)
target_include_directories(canopen_vm_test PRIVATE ${ATT_SOURCE_ROOT})
target_link_libraries(canopen_vm_test PRIVATE Eigen3::Eigen Threads::Threads)
set_target_properties(canopen_vm_test PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_link_options(canopen_vm_test PRIVATE -static)
att_warnings(canopen_vm_test)

# Boots qemu (~10-20 s wall under TCG, plus a one-time ~70 MB kernel download).
# Exit 77 = skipped (qemu or the kernel package unavailable; the reason is printed).
add_test(NAME canopen_qemu_vcan
  COMMAND ${ATT_SOURCE_ROOT}/tests/qemu/run_qemu_test.sh
          --cache ${CMAKE_BINARY_DIR}/qemu-cache --bin $<TARGET_FILE:canopen_vm_test> --timeout 240)
set_tests_properties(canopen_qemu_vcan PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS "canopen;qemu")
