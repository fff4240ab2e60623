#pragma once
// FLIR / Directed Perception PTU-D46/E46 ASCII protocol (NOTES section 7): pure encode/decode.
// Commands are an opcode, an optional signed integer, and a delimiter (we send a space). Replies
// are lines: "*" (ok), "* value" (query answer), "! message" (error), plus the asynchronous
// "!P"/"!T" a unit sends when an axis hits a limit, which may arrive alone or in front of another
// reply.
#include <optional>
#include <string>
#include <string_view>

namespace ldv::drivers::ptu {

// "PP" + "1234" + " ". `op` is one of the opcodes below; no argument makes it a query for
// position/limit/resolution opcodes, or a plain command (ED, FT, CI, A, H, V, R).
std::string encode(std::string_view op, std::optional<long> argument = std::nullopt);

inline constexpr std::string_view kPanPosition = "PP", kTiltPosition = "TP";
inline constexpr std::string_view kPanOffset = "PO", kTiltOffset = "TO";
inline constexpr std::string_view kPanSpeed = "PS", kTiltSpeed = "TS";
inline constexpr std::string_view kPanAccel = "PA", kTiltAccel = "TA";
inline constexpr std::string_view kPanResolution = "PR", kTiltResolution = "TR";
inline constexpr std::string_view kPanMin = "PN", kPanMax = "PX", kTiltMin = "TN", kTiltMax = "TX";
inline constexpr std::string_view kPanUpperSpeed = "PU", kTiltUpperSpeed = "TU";
inline constexpr std::string_view kAwait = "A", kHalt = "H", kTerse = "FT", kEchoOff = "ED",
                                  kIndependentMode = "CI", kReset = "R", kVersion = "V";

enum class ReplyKind {
  ok,     // "*"
  value,  // "* <text>"
  error,  // "! <message>"
  noise,  // anything else: echo, banner, a corrupted or partial line (skip and resync)
};

enum class LimitEvent { none, pan, tilt };

struct Reply {
  ReplyKind kind = ReplyKind::noise;
  std::string text;                     // value or error message, trimmed
  LimitEvent limit = LimitEvent::none;  // an asynchronous !P/!T found at the front of the line
  bool limit_only() const {
    return limit != LimitEvent::none && kind == ReplyKind::noise && text.empty();
  }
};

// One line without its terminator (CR and LF are stripped if present).
Reply decode_line(std::string_view line);

// Strict parses of a reply value. Terse replies are the bare number ("1234", "185.1428"); verbose
// ones embed it ("Current pan position is 1234"), so the last token that is a number is taken.
std::optional<long> parse_count(std::string_view value);
std::optional<double> parse_real(std::string_view value);

// Device side (emulators): one command token as received, e.g. "PP1234" or "PP" or "A".
struct Command {
  std::string op;                // upper-case opcode
  std::optional<long> argument;  // present if digits followed the opcode
  bool malformed = false;        // opcode not letters, or trailing junk after the number
};
Command decode_command(std::string_view token);

}  // namespace ldv::drivers::ptu
