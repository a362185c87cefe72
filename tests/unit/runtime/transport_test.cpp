#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "stoft/runtime/config.h"
#include "stoft/runtime/datagram.h"
#include "stoft/runtime/fuzz.h"
#include "stoft/runtime/socketcan.h"
#include "stoft/runtime/transport.h"

namespace stoft::runtime {
namespace {

TEST(SocketCan, StartFailsWithOneLineNamingTheInterfaceAndErrno) {
  // Where the kernel has no AF_CAN (these machines: errno 97) socket() fails; where it has one,
  // the interface does not exist. Either way: one line, the interface, the errno.
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const int probe_errno = errno;
  if (probe >= 0) ::close(probe);
  auto transport = make_socketcan_transport({{probe >= 0 ? "stoftnone0" : "can0", 0}});
  std::string why;
  ASSERT_FALSE(transport->start(&why));
  EXPECT_EQ(why.find('\n'), std::string::npos);
  if (probe < 0) {
    EXPECT_EQ(why, "socketcan: can0: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: errno " +
                       std::to_string(probe_errno) + " (" + std::strerror(probe_errno) + ")");
  } else {
    EXPECT_NE(why.find("stoftnone0"), std::string::npos);
    EXPECT_NE(why.find("errno"), std::string::npos);
  }
}

TEST(SocketCan, FramesConvertBothWays) {
  CanFrame f;
  f.id = 0x123;
  f.length = 6;
  for (int i = 0; i < 6; ++i) f.data[i] = static_cast<std::uint8_t>(10 + i);
  const can_frame k = to_linux_frame(f);
  EXPECT_EQ(k.can_id, 0x123u);
  EXPECT_EQ(k.can_dlc, 6);
  CanFrame back;
  ASSERT_TRUE(from_linux_frame(k, sizeof(can_frame), &back));
  EXPECT_EQ(back.id, f.id);
  EXPECT_EQ(back.length, 6);
  EXPECT_EQ(back.data, f.data);
  EXPECT_FALSE(from_linux_frame(k, sizeof(can_frame) - 1, &back));  // a short read

  // The kernel's bus-off error frame arrives as an error frame that is_bus_off recognises.
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | 0x40;
  err.can_dlc = 8;
  ASSERT_TRUE(from_linux_frame(err, sizeof(can_frame), &back));
  EXPECT_TRUE(back.error);
  EXPECT_TRUE(is_bus_off(back));
}

TEST(SocketCan, FilterPassesOnlyStandardDataFramesFromTheMasterId) {
  const can_filter filter = reply_filter(0);
  can_frame f{};
  f.can_id = 0;
  EXPECT_TRUE(passes(filter, f));
  f.can_id = 1;
  EXPECT_FALSE(passes(filter, f));
  f.can_id = CAN_EFF_FLAG | 0;
  EXPECT_FALSE(passes(filter, f));
  f.can_id = CAN_RTR_FLAG | 0;
  EXPECT_FALSE(passes(filter, f));
}

TEST(Datagram, RoundTripAndRefusals) {
  CanFrame frames[3];
  frames[0].id = 1;
  frames[0].length = 8;
  frames[0].data = {1, 2, 3, 4, 5, 6, 7, 8};
  frames[1].id = 0x1ABCDEF;
  frames[1].extended = true;
  frames[1].length = 2;
  frames[1].data[0] = 0xAA;
  frames[2].error = true;
  frames[2].id = kCanErrorBusOff;
  frames[2].length = 8;
  std::uint8_t buffer[128];
  const std::size_t size = encode_datagram(9, frames, 3, buffer, sizeof buffer);
  ASSERT_EQ(size, kDatagramHeader + (5 + 8) + (5 + 2) + (5 + 8));
  EXPECT_EQ(buffer[0], 2);
  EXPECT_EQ(buffer[2], 9);
  EXPECT_EQ(buffer[4], 3);
  CanFrame out[3];
  ASSERT_EQ(decode_datagram(buffer, size, out, 3), 3);
  EXPECT_EQ(out[0].data, frames[0].data);
  EXPECT_TRUE(out[1].extended);
  EXPECT_EQ(out[1].id, 0x1ABCDEFu);
  EXPECT_TRUE(is_bus_off(out[2]));
  EXPECT_EQ(decode_datagram(buffer, size - 1, out, 3), -1);  // truncated
  EXPECT_EQ(decode_datagram(buffer, size, out, 2), -1);      // more frames than room
  buffer[0] = 1;
  EXPECT_EQ(decode_datagram(buffer, size, out, 3), -1);      // another version
}

TEST(UdpTransport, CarriesFramesOnTheLoopback) {
  const int base = 40000 + static_cast<int>(::getpid() % 10000) * 2;
  auto a = make_udp_transport("127.0.0.1", {{"can0", base, base + 1}});
  auto b = make_udp_transport("127.0.0.1", {{"can0", base + 1, base}});
  std::string why;
  ASSERT_TRUE(a->start(&why)) << why;
  ASSERT_TRUE(b->start(&why)) << why;
  CanFrame f;
  f.id = 7;
  f.length = 8;
  f.data[3] = 42;
  for (int i = 0; i < 3; ++i) a->send(0, f);
  a->flush();
  CanFrame in[8];
  int n = 0;
  for (int tries = 0; tries < 200 && n < 3; ++tries) {
    n += b->receive(0, in + n, 8 - n);
    if (n < 3) ::usleep(1000);
  }
  ASSERT_EQ(n, 3);
  EXPECT_EQ(in[2].data[3], 42);
  EXPECT_EQ(a->counters(0).frames_sent, 3);
  EXPECT_EQ(b->counters(0).frames_received, 3);
}

TEST(Fuzz, RandomAndMutatedFramesAreRejectedOrDecodedInRange) {
  std::string why;
  const auto config = load_config(std::string(STOFT_SOURCE_DIR) + "/runtime/config/pearl.yaml", &why);
  ASSERT_TRUE(config) << why;
  const FuzzCounts c = fuzz_decoders(*config, 20000, 3);
  EXPECT_EQ(c.frames, 20000);
  EXPECT_EQ(c.violations, 0);
  EXPECT_EQ(c.decoded + c.rejected, c.frames);
  EXPECT_GT(c.decoded, 1000);   // the mutations keep many frames valid...
  EXPECT_GT(c.rejected, 5000);  // ...and break many
  EXPECT_GT(c.datagrams_refused, 0);
}

}  // namespace
}  // namespace stoft::runtime
