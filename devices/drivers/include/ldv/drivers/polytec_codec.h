#pragma once
// Polytec OFV-5000 RS-232 command set (NOTES section 7): lines "Verb,Device,Index,Property[,Value]"
// ending in LF. Replies are one line each: the value for Get/GetDevInfo, and (with
// "Set,Interface,0,Acknowledge,On") an acknowledgement for Set. The manual's exact ack and error
// texts are not public: we accept "OK"/"Ok"/"ACK" as the acknowledgement and any line starting
// with "Error" or "Err" as an error (docs/devices.md says so).
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ldv/devices/status.h"
#include "ldv/devices/vibrometer.h"

namespace ldv::drivers::polytec {

struct Request {
  std::string verb;    // Get, Set, GetDevInfo
  std::string device;  // Controller, SensorHead, SignalLevel, VeloDec, Interface
  int index = 0;
  std::string property;             // Focus, AutoFocus, Laser, Range, ...
  std::vector<std::string> values;  // after the property (AutoFocusArea has two)
};

// "Get,SensorHead,0,Focus\n". Fields must not contain ',' or control characters.
std::string encode(const Request& request);
Request get(std::string device, std::string property, int index = 0);
Request get_dev_info(std::string device, std::string property, int index = 0);
Request set(std::string device, std::string property, std::vector<std::string> values,
            int index = 0);

// Device side: parses one line (terminator stripped or not). protocol_error names the problem.
Result<Request> decode_request(std::string_view line);

enum class ReplyKind { value, ack, error, echo, empty };
struct Reply {
  ReplyKind kind = ReplyKind::empty;
  std::string text;  // trimmed line
};
// `sent` is the request line as sent (with or without LF), to recognise an echo of it.
Reply decode_reply(std::string_view line, std::string_view sent = {});

// Value parsers; nullopt on anything but the exact form.
std::optional<int> parse_int(std::string_view text);
std::optional<std::pair<int, int>> parse_int_pair(std::string_view text);  // "0,3300"
// "1mm/s/V" -> 1.0 (also "10 mm/s/V"); the velocity decoder's range in mm/s per volt.
std::optional<double> parse_velocity_range(std::string_view text);
std::string format_velocity_range(double mm_s_per_v);
std::optional<AutofocusState> parse_autofocus_result(std::string_view text);
std::string format_autofocus_result(AutofocusState state);
std::string format_span(AutofocusSpan span);  // Full, Medium, Small
std::optional<AutofocusSpan> parse_span(std::string_view text);

}  // namespace ldv::drivers::polytec
