#include <gtest/gtest.h>

#include "ldv/drivers/polytec_codec.h"

namespace ldv::drivers::polytec {
namespace {

TEST(PolytecCodec, EncodesEveryCommandWeSend) {
  EXPECT_EQ(encode(get_dev_info("Controller", "Name")), "GetDevInfo,Controller,0,Name\n");
  EXPECT_EQ(encode(get("SignalLevel", "Value")), "Get,SignalLevel,0,Value\n");
  EXPECT_EQ(encode(set("SensorHead", "StatusUpdate", {})), "Set,SensorHead,0,StatusUpdate\n");
  EXPECT_EQ(encode(get("SensorHead", "Focus")), "Get,SensorHead,0,Focus\n");
  EXPECT_EQ(encode(get_dev_info("SensorHead", "Focus")), "GetDevInfo,SensorHead,0,Focus\n");
  EXPECT_EQ(encode(set("SensorHead", "Focus", {"2581"})), "Set,SensorHead,0,Focus,2581\n");
  EXPECT_EQ(encode(set("SensorHead", "AutoFocusSpan", {format_span(AutofocusSpan::medium)})),
            "Set,SensorHead,0,AutoFocusSpan,Medium\n");
  EXPECT_EQ(encode(set("SensorHead", "AutoFocusArea", {"2500", "2700"})),
            "Set,SensorHead,0,AutoFocusArea,2500,2700\n");
  EXPECT_EQ(encode(set("SensorHead", "AutoFocus", {"Search"})),
            "Set,SensorHead,0,AutoFocus,Search\n");
  EXPECT_EQ(encode(get("SensorHead", "AutoFocusResult")), "Get,SensorHead,0,AutoFocusResult\n");
  EXPECT_EQ(encode(set("SensorHead", "Laser", {"1"})), "Set,SensorHead,0,Laser,1\n");
  EXPECT_EQ(encode(set("VeloDec", "Range", {format_velocity_range(1.0)}, 1)),
            "Set,VeloDec,1,Range,1mm/s/V\n");
  EXPECT_EQ(encode(set("Interface", "Echo", {"Off"})), "Set,Interface,0,Echo,Off\n");
  EXPECT_EQ(encode(set("Interface", "Acknowledge", {"On"})), "Set,Interface,0,Acknowledge,On\n");
}

TEST(PolytecCodec, DecodesRequestsOnTheDeviceSide) {
  auto r = decode_request("Set,SensorHead,0,AutoFocusArea,2500,2700\r\n");
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->verb, "Set");
  EXPECT_EQ(r->device, "SensorHead");
  EXPECT_EQ(r->index, 0);
  EXPECT_EQ(r->property, "AutoFocusArea");
  ASSERT_EQ(r->values.size(), 2u);
  EXPECT_EQ(r->values[1], "2700");
  EXPECT_FALSE(decode_request("").ok());
  EXPECT_FALSE(decode_request("Get,SensorHead").ok());
  EXPECT_FALSE(decode_request("Fetch,SensorHead,0,Focus").ok());
  EXPECT_FALSE(decode_request("Get,SensorHead,x,Focus").ok());
  EXPECT_FALSE(decode_request("Get,SensorHead,-1,Focus").ok());
  EXPECT_FALSE(decode_request("Get,,0,Focus").ok());
  EXPECT_FALSE(decode_request(std::string("Get,Sensor\x01Head,0,Focus")).ok());
}

TEST(PolytecCodec, ClassifiesReplies) {
  EXPECT_EQ(decode_reply("2581\n").kind, ReplyKind::value);
  EXPECT_EQ(decode_reply("2581\n").text, "2581");
  EXPECT_EQ(decode_reply("OK\r\n").kind, ReplyKind::ack);
  EXPECT_EQ(decode_reply("Error: unknown property").kind, ReplyKind::error);
  EXPECT_EQ(decode_reply("Get,SensorHead,0,Focus", "Get,SensorHead,0,Focus\n").kind,
            ReplyKind::echo);
  EXPECT_EQ(decode_reply("\r\n").kind, ReplyKind::empty);
  auto bin =
      decode_reply(std::string("25\xA5"
                               "1"));
  EXPECT_EQ(bin.kind, ReplyKind::error);
  EXPECT_EQ(bin.text, "<unprintable reply>");
}

TEST(PolytecCodec, ParsesValuesStrictly) {
  EXPECT_EQ(parse_int("2581"), 2581);
  EXPECT_EQ(parse_int(" -3 "), -3);
  EXPECT_FALSE(parse_int("25x").has_value());
  EXPECT_FALSE(parse_int("").has_value());
  auto pair = parse_int_pair("0,3300");
  ASSERT_TRUE(pair.has_value());
  EXPECT_EQ(pair->first, 0);
  EXPECT_EQ(pair->second, 3300);
  EXPECT_FALSE(parse_int_pair("0;3300").has_value());
  EXPECT_FALSE(parse_int_pair("0,3300,1").has_value());
  EXPECT_EQ(parse_velocity_range("1mm/s/V"), 1.0);
  EXPECT_EQ(parse_velocity_range("50 mm/s/V"), 50.0);
  EXPECT_FALSE(parse_velocity_range("1m/s/V").has_value());
  EXPECT_FALSE(parse_velocity_range("-1mm/s/V").has_value());
  EXPECT_FALSE(parse_velocity_range("mm/s/V").has_value());
  EXPECT_EQ(format_velocity_range(10), "10mm/s/V");
  EXPECT_EQ(parse_autofocus_result("Found"), AutofocusState::found);
  EXPECT_EQ(parse_autofocus_result("Searching"), AutofocusState::searching);
  EXPECT_EQ(parse_autofocus_result("NotFound"), AutofocusState::failed);
  EXPECT_FALSE(parse_autofocus_result("Maybe").has_value());
  for (auto s : {AutofocusState::found, AutofocusState::searching, AutofocusState::failed,
                 AutofocusState::idle})
    EXPECT_EQ(parse_autofocus_result(format_autofocus_result(s)), s);
  for (auto s : {AutofocusSpan::full, AutofocusSpan::medium, AutofocusSpan::small})
    EXPECT_EQ(parse_span(format_span(s)), s);
  EXPECT_FALSE(parse_span("Huge").has_value());
}

}  // namespace
}  // namespace ldv::drivers::polytec
