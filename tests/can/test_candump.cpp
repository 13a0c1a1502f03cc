// can-utils' candump -L line format (can/candump.hpp).
#include <gtest/gtest.h>

#include <can/candump.hpp>
#include <can/drive_protocol.hpp>
#include <string>

using namespace can;

static std::string line(const Frame& f, const char* ifname = "vcan0") {
  char buf[kCandumpLineMax];
  const std::size_t n = format_candump(f, ifname, buf, sizeof buf);
  return std::string(buf, n);
}

TEST(Candump, ClassicFrame) {
  Frame f = Frame::classic(0x123, 4);
  f.data[0] = 0xDE; f.data[1] = 0xAD; f.data[2] = 0xBE; f.data[3] = 0xEF;
  f.t_ns = 1700000000123456789LL;
  EXPECT_EQ(line(f), "(1700000000.123456) vcan0 123#DEADBEEF");
}

TEST(Candump, FdFrameWithBitRateSwitch) {
  Frame f = Frame::fd_brs(0x123, 4);
  f.data[0] = 0xDE; f.data[1] = 0xAD; f.data[2] = 0xBE; f.data[3] = 0xEF;
  f.t_ns = 1700000000123456000LL;
  EXPECT_EQ(line(f), "(1700000000.123456) vcan0 123##1DEADBEEF");
  f.flags = kFlagBrs | kFlagEsi;
  EXPECT_EQ(line(f), "(1700000000.123456) vcan0 123##3DEADBEEF");
  f.flags = 0;
  f.len = 0;
  EXPECT_EQ(line(f), "(1700000000.123456) vcan0 123##0");
}

TEST(Candump, ExtendedRemoteAndErrorFrames) {
  Frame e = Frame::classic(0x1ABCDE, 1);
  e.eff = true;
  e.data[0] = 0x0a;
  e.t_ns = 5'000'001'000;
  EXPECT_EQ(line(e, "can0"), "(0000000005.000001) can0 001ABCDE#0A");
  Frame r = Frame::classic(0x701, 0);
  r.rtr = true;
  EXPECT_EQ(line(r), "(0000000000.000000) vcan0 701#R");
  Frame err = Frame::classic(kErrBusOff, 8);
  err.error = true;
  EXPECT_EQ(line(err), "(0000000000.000000) vcan0 20000040#0000000000000000");
}

TEST(Candump, ADriveBusFeedbackFrame) {
  const Frame f = encode_feedback(1, {0x0237, 1, 0, -1, 9, 0});
  EXPECT_EQ(line(f), "(0000000000.000000) vcan0 181##13702010000000000FFFF0900");
}
