#include "drivers/canopen/inproc_bus.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace att::drivers::canopen {
namespace {

using namespace std::chrono_literals;

CanFrame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = 1;
  f.data[0] = b0;
  return f;
}

TEST(InProcBus, EveryOtherEndpointReceivesNotTheSender) {
  auto bus = InProcBus::create();
  auto a = bus->endpoint("a");
  auto b = bus->endpoint("b");
  auto c = bus->endpoint("c");
  ASSERT_EQ(a->send(frame(0x123, 7)), TxStatus::kOk);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_EQ(f.data[0], 7);
  EXPECT_NE(f.stamp, hal::Time{});
  ASSERT_EQ(c->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(a->receive(f, 0ms), RxStatus::kTimeout);
  EXPECT_EQ(a->counters().tx_frames, 1u);
  EXPECT_EQ(b->counters().rx_frames, 1u);
  EXPECT_EQ(a->name(), "inproc:a");
}

TEST(InProcBus, FiltersAndExtendedIds) {
  auto bus = InProcBus::create();
  auto a = bus->endpoint("a");
  auto b = bus->endpoint("b");
  b->set_filters({{0x180, 0x780, false}});  // any TPDO1
  a->send(frame(0x181));
  a->send(frame(0x601));
  CanFrame ext = frame(0x181);
  ext.extended = true;
  a->send(ext);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(f.id, 0x181u);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(b->receive(f, 0ms), RxStatus::kTimeout);
}

TEST(InProcBus, BoundedQueueDropsNewestAndCounts) {
  auto bus = InProcBus::create();
  auto a = bus->endpoint("a");
  auto b = bus->endpoint("b", 4);
  for (int i = 0; i < 10; ++i) a->send(frame(0x100, static_cast<std::uint8_t>(i)));
  EXPECT_EQ(b->counters().rx_overruns, 6u);
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(f.data[0], 0);  // the oldest frames are kept
}

TEST(InProcBus, ReceiveTimesOutAndWakesOnSend) {
  auto bus = InProcBus::create();
  auto a = bus->endpoint("a");
  auto b = bus->endpoint("b");
  CanFrame f;
  EXPECT_EQ(b->receive(f, 2ms), RxStatus::kTimeout);
  std::thread t([&] {
    std::this_thread::sleep_for(5ms);
    a->send(frame(0x42));
  });
  EXPECT_EQ(b->receive(f, 2s), RxStatus::kOk);
  EXPECT_EQ(f.id, 0x42u);
  t.join();
}

TEST(InProcBus, FaultInjectionDropAndBusOff) {
  auto bus = InProcBus::create();
  auto a = bus->endpoint("a");
  auto b = bus->endpoint("b");
  b->set_error_reporting(true);
  bus->drop_next(2);
  a->send(frame(1));
  a->send(frame(2));
  a->send(frame(3));
  CanFrame f;
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(f.id, 3u);
  EXPECT_EQ(bus->frames_dropped(), 2u);

  bus->set_drop_filter([](const CanFrame& x) { return x.id == 0x702; });
  a->send(frame(0x702));
  a->send(frame(0x703));
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_EQ(f.id, 0x703u);
  bus->set_drop_filter(nullptr);

  bus->set_bus_off(true);
  EXPECT_EQ(a->send(frame(5)), TxStatus::kBusOff);
  EXPECT_EQ(a->bus_state(), BusState::kBusOff);  // a does not report errors, still tracks
  ASSERT_EQ(b->receive(f, 0ms), RxStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_TRUE(decode_error_frame(f).bus_off);
  EXPECT_EQ(a->receive(f, 0ms), RxStatus::kTimeout);  // error frames not enabled on a
  bus->set_bus_off(false);
  EXPECT_EQ(a->bus_state(), BusState::kErrorActive);
  EXPECT_EQ(a->send(frame(6)), TxStatus::kOk);
  EXPECT_GE(a->counters().tx_errors, 1u);
}

TEST(InProcBus, ConcurrentSendersLoseNothing) {
  auto bus = InProcBus::create();
  auto rx = bus->endpoint("rx", 100000);
  std::vector<std::thread> ts;
  for (int k = 0; k < 4; ++k) {
    ts.emplace_back([&, k] {
      auto ep = bus->endpoint("tx" + std::to_string(k));
      for (int i = 0; i < 1000; ++i) ep->send(frame(0x100 + static_cast<std::uint32_t>(k)));
    });
  }
  for (auto& t : ts) t.join();
  int n = 0;
  CanFrame f;
  while (rx->receive(f, 0ms) == RxStatus::kOk) ++n;
  EXPECT_EQ(n, 4000);
}

}  // namespace
}  // namespace att::drivers::canopen
