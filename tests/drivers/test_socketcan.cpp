// SocketCAN pieces without a kernel CAN stack: struct can_frame conversion, error-frame
// decoding, the timestamp clock change, and the clear failure where AF_CAN is missing.
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>

#include "drivers/socketcan_frame.hpp"
#include "drivers/socketcan_imu.hpp"

namespace calstand::drivers {
namespace {

TEST(SocketCanFrame, ConvertsStandardExtendedAndRemoteFrames) {
  can_frame std_frame{};
  std_frame.can_id = 0x123;
  std_frame.can_dlc = 3;
  std_frame.data[0] = 0xAA;
  std_frame.data[2] = 0x55;
  auto f = from_linux_frame(std_frame);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->id, 0x123u);
  EXPECT_FALSE(f->extended);
  EXPECT_FALSE(f->rtr);
  EXPECT_EQ(f->dlc, 3);
  EXPECT_EQ(f->data[0], 0xAA);
  EXPECT_EQ(f->data[2], 0x55);

  can_frame ext{};
  ext.can_id = 0x18FF0101 | CAN_EFF_FLAG;
  ext.can_dlc = 8;
  auto e = from_linux_frame(ext);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->id, 0x18FF0101u);
  EXPECT_TRUE(e->extended);

  can_frame rtr{};
  rtr.can_id = 0x7FF | CAN_RTR_FLAG;
  rtr.can_dlc = 2;
  rtr.data[0] = 0x99;  // junk in a remote frame's payload is not copied
  auto r = from_linux_frame(rtr);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->rtr);
  EXPECT_EQ(r->data[0], 0);

  can_frame bad{};
  bad.can_id = 0x10;
  bad.can_dlc = 9;
  EXPECT_FALSE(from_linux_frame(bad));

  // And back: the kernel's flags in can_id.
  const can_frame back = to_linux_frame(*e);
  EXPECT_EQ(back.can_id, 0x18FF0101u | CAN_EFF_FLAG);
  EXPECT_EQ(to_linux_frame(*r).can_id, 0x7FFu | CAN_RTR_FLAG);
}

TEST(SocketCanFrame, DecodesErrorFrames) {
  can_frame busoff{};
  busoff.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  busoff.can_dlc = CAN_ERR_DLC;
  EXPECT_FALSE(from_linux_frame(busoff));  // not data
  auto c = decode_error_frame(busoff);
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->bus_off);
  EXPECT_EQ(c->describe(), "bus-off");

  can_frame passive{};
  passive.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  passive.can_dlc = CAN_ERR_DLC;
  passive.data[1] = CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_OVERFLOW;
  auto p = decode_error_frame(passive);
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->bus_off);
  EXPECT_TRUE(p->error_passive);
  EXPECT_TRUE(p->rx_overflow);
  EXPECT_EQ(p->describe(), "error-passive, rx-overflow");

  can_frame data{};
  data.can_id = 0x100;
  EXPECT_FALSE(decode_error_frame(data));
}

TEST(SocketCanFrame, KernelTimestampMovesOntoTheMonotonicClock) {
  // Received 1.5 ms before "now": the monotonic stamp is 1.5 ms before monotonic now.
  const int64_t real_now = 1'700'000'000'000'000'000;
  const int64_t mono_now = 5'000'000'000;
  EXPECT_EQ(realtime_to_monotonic_ns(real_now - 1'500'000, real_now, mono_now),
            mono_now - 1'500'000);
}

bool kernel_has_af_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(SocketCanImu, FailsWithAClearMessageWithoutAfCan) {
  if (kernel_has_af_can()) GTEST_SKIP() << "this kernel has AF_CAN";
  config::ImuConfig c;
  c.transport = config::ImuTransport::socketcan;
  c.interface = "can0";
  c.sample_frame = 0x101;
  std::vector<protocol::CanSignalSpec> sigs;
  for (int q = 0; q < 6; ++q) {
    protocol::CanSignalSpec s;
    s.quantity = static_cast<protocol::Quantity>(q);
    s.frame_id = q < 3 ? 0x100 : 0x101;
    s.start_bit = 16 * (q % 3);
    sigs.push_back(s);
  }
  SocketCanImu imu(c, sigs);
  boost::asio::io_context io;
  auto r = imu.start(
      io, [](const ImuSample&) {}, [](const Error&) {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message,
            "SocketCAN unavailable: the kernel has no AF_CAN support (socket: Address family not "
            "supported)");
}

}  // namespace
}  // namespace calstand::drivers
