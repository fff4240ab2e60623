#include <gtest/gtest.h>

#include "ldv/drivers/ptu_codec.h"

namespace ldv::drivers::ptu {
namespace {

TEST(PtuCodec, EncodesCommandsByteForByte) {
  EXPECT_EQ(encode(kPanPosition, 1234), "PP1234 ");
  EXPECT_EQ(encode(kTiltPosition, -567), "TP-567 ");
  EXPECT_EQ(encode(kPanPosition), "PP ");
  EXPECT_EQ(encode(kPanSpeed, 1000), "PS1000 ");
  EXPECT_EQ(encode(kTiltSpeed, 1), "TS1 ");
  EXPECT_EQ(encode(kPanOffset, -10), "PO-10 ");
  EXPECT_EQ(encode(kPanResolution), "PR ");
  EXPECT_EQ(encode(kTiltResolution), "TR ");
  EXPECT_EQ(encode(kPanMin), "PN ");
  EXPECT_EQ(encode(kPanMax), "PX ");
  EXPECT_EQ(encode(kTiltMin), "TN ");
  EXPECT_EQ(encode(kTiltMax), "TX ");
  EXPECT_EQ(encode(kPanUpperSpeed), "PU ");
  EXPECT_EQ(encode(kAwait), "A ");
  EXPECT_EQ(encode(kHalt), "H ");
  EXPECT_EQ(encode(kTerse), "FT ");
  EXPECT_EQ(encode(kEchoOff), "ED ");
  EXPECT_EQ(encode(kIndependentMode), "CI ");
  EXPECT_EQ(encode(kVersion), "V ");
  EXPECT_EQ(encode(kReset), "R ");
}

TEST(PtuCodec, DecodesReplies) {
  auto ok = decode_line("*\r\n");
  EXPECT_EQ(ok.kind, ReplyKind::ok);
  EXPECT_EQ(ok.limit, LimitEvent::none);
  auto v = decode_line("* 1234\r");
  EXPECT_EQ(v.kind, ReplyKind::value);
  EXPECT_EQ(v.text, "1234");
  EXPECT_EQ(parse_count(v.text), 1234);
  auto verbose = decode_line("* Current Pan position is -200");
  EXPECT_EQ(verbose.kind, ReplyKind::value);
  EXPECT_EQ(parse_count(verbose.text), -200);
  auto res = decode_line("* 46.2857 seconds arc per position");
  ASSERT_TRUE(parse_real(res.text).has_value());
  EXPECT_DOUBLE_EQ(*parse_real(res.text), 46.2857);
  auto err = decode_line("! Illegal argument\r\n");
  EXPECT_EQ(err.kind, ReplyKind::error);
  EXPECT_EQ(err.text, "Illegal argument");
}

TEST(PtuCodec, DecodesAsynchronousLimitNotices) {
  auto p = decode_line("!P");
  EXPECT_EQ(p.limit, LimitEvent::pan);
  EXPECT_TRUE(p.limit_only());
  auto t = decode_line("!T\r");
  EXPECT_EQ(t.limit, LimitEvent::tilt);
  EXPECT_TRUE(t.limit_only());
  // A notice glued in front of a reply leaves the reply intact.
  auto glued = decode_line("!P* 17");
  EXPECT_EQ(glued.limit, LimitEvent::pan);
  EXPECT_EQ(glued.kind, ReplyKind::value);
  EXPECT_EQ(glued.text, "17");
  EXPECT_FALSE(glued.limit_only());
  // An error message starting with P is not a notice.
  auto e = decode_line("! Pan limit");
  EXPECT_EQ(e.kind, ReplyKind::error);
  EXPECT_EQ(e.limit, LimitEvent::none);
}

TEST(PtuCodec, MalformedRepliesAreNoiseOrUnparseable) {
  EXPECT_EQ(decode_line("").kind, ReplyKind::noise);
  EXPECT_EQ(decode_line("PTU-D46 emulator ready").kind, ReplyKind::noise);
  auto bin =
      decode_line(std::string("* 12\xA5"
                              "4"));
  EXPECT_EQ(bin.kind, ReplyKind::noise);
  EXPECT_EQ(bin.text, "<unprintable>");
  EXPECT_FALSE(parse_count("12x4").has_value());
  EXPECT_FALSE(parse_count("").has_value());
  EXPECT_FALSE(parse_count("abc").has_value());
  EXPECT_FALSE(parse_real("seconds").has_value());
  EXPECT_EQ(parse_count("99999999999999999999"), std::nullopt);
}

TEST(PtuCodec, DecodesCommandsOnTheDeviceSide) {
  auto c = decode_command("PP1234");
  EXPECT_EQ(c.op, "PP");
  ASSERT_TRUE(c.argument.has_value());
  EXPECT_EQ(*c.argument, 1234);
  EXPECT_FALSE(c.malformed);
  auto q = decode_command("tp");
  EXPECT_EQ(q.op, "TP");
  EXPECT_FALSE(q.argument.has_value());
  auto n = decode_command("PO-25");
  EXPECT_EQ(*n.argument, -25);
  EXPECT_TRUE(decode_command("PP12a").malformed);
  EXPECT_TRUE(decode_command("123").malformed);
  EXPECT_TRUE(decode_command("PP--1").malformed);
}

}  // namespace
}  // namespace ldv::drivers::ptu
