// SocketCAN on this host: the kernel may have no AF_CAN; then opening must fail with a
// clear message (never crash). Where CAN exists (the qemu test), the real behaviour is
// tested in tests/qemu/.
#include "drivers/canopen/socketcan.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace att::drivers::canopen {
namespace {

TEST(SocketCan, OpeningAMissingInterfaceFailsClearly) {
  try {
    auto t = make_socketcan("nocan_x9");
    FAIL() << "opened a non-existent CAN interface";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("socketcan"), std::string::npos) << what;
    EXPECT_NE(what.find("nocan_x9"), std::string::npos) << what;
  }
}

TEST(SocketCan, InvalidNamesRejected) {
  EXPECT_THROW(make_socketcan(""), std::runtime_error);
  EXPECT_THROW(make_socketcan("a_very_long_interface_name"), std::runtime_error);
}

}  // namespace
}  // namespace att::drivers::canopen
