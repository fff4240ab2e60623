#include <gtest/gtest.h>

#include "ldv/drivers/visca_codec.h"

namespace ldv::drivers::visca {
namespace {

TEST(ViscaCodec, EncodesCommandsByteForByte) {
  EXPECT_EQ(hex(encode_address_set()), "88 30 01 FF");
  EXPECT_EQ(hex(encode_if_clear(1)), "81 01 00 01 FF");
  EXPECT_EQ(hex(encode_pan_tilt_absolute(1, 0x18, 0x14, 0x1234, -1)),
            "81 01 06 02 18 14 01 02 03 04 0F 0F 0F 0F FF");
  EXPECT_EQ(hex(encode_pan_tilt_absolute(2, 1, 1, -2267, 1200)),
            "82 01 06 02 01 01 0F 07 02 05 00 04 0B 00 FF");
  EXPECT_EQ(hex(encode_pan_tilt_inquiry(1)), "81 09 06 12 FF");
  EXPECT_EQ(hex(encode_zoom_direct(1, 0x4000)), "81 01 04 47 04 00 00 00 FF");
  EXPECT_EQ(hex(encode_zoom_direct(3, 0x0ABC)), "83 01 04 47 00 0A 0B 0C FF");
  EXPECT_EQ(hex(encode_zoom_inquiry(1)), "81 09 04 47 FF");
  EXPECT_EQ(hex(encode_version_inquiry(1)), "81 09 00 02 FF");
}

TEST(ViscaCodec, DecodesCommandsRoundTrip) {
  auto c = decode_command(encode_pan_tilt_absolute(1, 0x18, 0x14, -300, 450));
  ASSERT_EQ(c.kind, CommandKind::pan_tilt_absolute) << c.problem;
  EXPECT_EQ(c.address, 1);
  EXPECT_EQ(c.pan_speed, 0x18);
  EXPECT_EQ(c.tilt_speed, 0x14);
  EXPECT_EQ(c.pan_counts, -300);
  EXPECT_EQ(c.tilt_counts, 450);
  auto z = decode_command(encode_zoom_direct(1, 12345));
  ASSERT_EQ(z.kind, CommandKind::zoom_direct);
  EXPECT_EQ(z.zoom, 12345);
  EXPECT_EQ(decode_command(encode_address_set()).kind, CommandKind::address_set);
  EXPECT_EQ(decode_command(encode_if_clear(1)).kind, CommandKind::if_clear);
  EXPECT_EQ(decode_command(encode_pan_tilt_inquiry(1)).kind, CommandKind::pan_tilt_inquiry);
  EXPECT_EQ(decode_command(encode_zoom_inquiry(1)).kind, CommandKind::zoom_inquiry);
  EXPECT_EQ(decode_command(encode_version_inquiry(1)).kind, CommandKind::version_inquiry);
  EXPECT_EQ(decode_command(Bytes{0x81, 0x01, 0x04, 0x00, 0x02, 0xFF}).kind, CommandKind::unknown);
}

TEST(ViscaCodec, RejectsMalformedCommands) {
  EXPECT_EQ(decode_command(Bytes{0x81, 0xFF}).kind, CommandKind::malformed);
  EXPECT_EQ(decode_command(Bytes{0x81, 0x09, 0x06, 0x12}).kind, CommandKind::malformed);  // no FF
  EXPECT_EQ(decode_command(Bytes{0x71, 0x09, 0x06, 0x12, 0xFF}).kind, CommandKind::malformed);
  EXPECT_EQ(decode_command(Bytes{0x80, 0x09, 0x06, 0x12, 0xFF}).kind,
            CommandKind::malformed);  // address 0
  Bytes pt = encode_pan_tilt_absolute(1, 1, 1, 0, 0);
  pt[7] = 0x10;  // nibble above 0F
  EXPECT_EQ(decode_command(pt).kind, CommandKind::malformed);
  pt = encode_pan_tilt_absolute(1, 1, 1, 0, 0);
  pt.erase(pt.begin() + 6);
  EXPECT_EQ(decode_command(pt).kind, CommandKind::malformed);  // 14 bytes
  EXPECT_EQ(decode_command(Bytes{0x81, 0x01, 0xFF, 0x47, 0xFF}).kind, CommandKind::malformed);
}

TEST(ViscaCodec, EncodesAndDecodesReplies) {
  EXPECT_EQ(hex(encode_ack(1, 1)), "90 41 FF");
  EXPECT_EQ(hex(encode_completion(1, 2)), "90 52 FF");
  EXPECT_EQ(hex(encode_error(1, 1, kNotExecutable)), "90 61 41 FF");
  EXPECT_EQ(hex(encode_error(1, 0, kSyntax)), "90 60 02 FF");
  EXPECT_EQ(hex(encode_address_reply(2)), "88 30 02 FF");
  EXPECT_EQ(hex(encode_completion(1, 0, encode_pan_tilt_payload(-2, 16))),
            "90 50 0F 0F 0F 0E 00 00 01 00 FF");
  EXPECT_EQ(hex(encode_completion(1, 0, encode_zoom_payload(0x4000))), "90 50 04 00 00 00 FF");

  auto ack = decode_reply(Bytes{0x90, 0x41, 0xFF});
  EXPECT_EQ(ack.kind, ReplyKind::ack);
  EXPECT_EQ(ack.address, 1);
  EXPECT_EQ(ack.socket, 1);
  auto done = decode_reply(Bytes{0xA0, 0x52, 0xFF});
  EXPECT_EQ(done.kind, ReplyKind::completion);
  EXPECT_EQ(done.address, 2);
  EXPECT_EQ(done.socket, 2);
  auto err = decode_reply(Bytes{0x90, 0x60, 0x03, 0xFF});
  EXPECT_EQ(err.kind, ReplyKind::error);
  EXPECT_EQ(err.error_code, kBufferFull);
  auto addr = decode_reply(Bytes{0x88, 0x30, 0x02, 0xFF});
  EXPECT_EQ(addr.kind, ReplyKind::address_set);
  EXPECT_EQ(addr.next_address, 2);
  auto inq = decode_reply(encode_completion(1, 0, encode_pan_tilt_payload(-2267, 1200)));
  ASSERT_EQ(inq.kind, ReplyKind::completion);
  auto pt = decode_pan_tilt_payload(inq.payload);
  ASSERT_TRUE(pt.has_value());
  EXPECT_EQ(pt->first, -2267);
  EXPECT_EQ(pt->second, 1200);
  EXPECT_EQ(decode_zoom_payload(encode_zoom_payload(9999)), 9999);
}

TEST(ViscaCodec, RejectsMalformedReplies) {
  EXPECT_EQ(decode_reply(Bytes{0x90, 0xFF}).kind, ReplyKind::malformed);
  EXPECT_EQ(decode_reply(Bytes{0x90, 0x41}).kind, ReplyKind::malformed);
  EXPECT_EQ(decode_reply(Bytes{0x90, 0x41, 0x00, 0xFF}).kind, ReplyKind::malformed);  // ACK of 4
  EXPECT_EQ(decode_reply(Bytes{0x90, 0x61, 0xFF}).kind, ReplyKind::malformed);        // error of 3
  EXPECT_EQ(decode_reply(Bytes{0x90, 0xA5, 0xFF}).kind, ReplyKind::malformed);
  EXPECT_EQ(decode_reply(Bytes{0x80, 0x41, 0xFF}).kind, ReplyKind::malformed);  // z = 8
  EXPECT_EQ(decode_reply(Bytes{0x91, 0x41, 0xFF}).kind, ReplyKind::malformed);
  EXPECT_EQ(decode_reply(Bytes{0x88, 0x30, 0x09, 0xFF}).kind, ReplyKind::malformed);
  EXPECT_FALSE(decode_pan_tilt_payload(Bytes{0, 0, 0, 0xA5, 0, 0, 0, 0}).has_value());
  EXPECT_FALSE(decode_pan_tilt_payload(Bytes{0, 0, 0}).has_value());
  EXPECT_FALSE(decode_zoom_payload(Bytes{0, 0, 0x10, 0}).has_value());
}

TEST(ViscaCodec, MapsErrorsToStatusCodes) {
  EXPECT_EQ(error_status(kMessageLength, "PTZ").code(), StatusCode::protocol_error);
  EXPECT_EQ(error_status(kSyntax, "PTZ").code(), StatusCode::protocol_error);
  EXPECT_EQ(error_status(kBufferFull, "PTZ").code(), StatusCode::busy);
  EXPECT_EQ(error_status(kCancelled, "PTZ").code(), StatusCode::cancelled);
  EXPECT_EQ(error_status(kNoSocket, "PTZ").code(), StatusCode::device_error);
  EXPECT_EQ(error_status(kNotExecutable, "PTZ").code(), StatusCode::device_error);
  EXPECT_EQ(error_status(kNotExecutable, "PTZ").message(),
            "PTZ: VISCA error 41 (command not executable)");
}

TEST(ViscaCodec, EncodesAndDecodesIpHeader) {
  const Bytes inq = encode_pan_tilt_inquiry(1);
  EXPECT_EQ(hex(encode_ip(kIpInquiry, 0x01020304, inq)), "01 10 00 05 01 02 03 04 81 09 06 12 FF");
  EXPECT_EQ(hex(encode_sequence_reset()), "02 00 00 01 00 00 00 00 01");
  auto m = decode_ip(encode_ip(kIpReply, 7, encode_ack(1, 1)));
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->type, kIpReply);
  EXPECT_EQ(m->sequence, 7u);
  EXPECT_EQ(hex(m->payload), "90 41 FF");
  EXPECT_FALSE(decode_ip(Bytes{0x01, 0x00, 0x00}).ok());
  Bytes bad_len = encode_ip(kIpCommand, 1, inq);
  bad_len.pop_back();
  EXPECT_EQ(decode_ip(bad_len).status().code(), StatusCode::protocol_error);
  Bytes bad_type = encode_ip(0x0333, 1, inq);
  EXPECT_EQ(decode_ip(bad_type).status().code(), StatusCode::protocol_error);
}

}  // namespace
}  // namespace ldv::drivers::visca
