#include "ldv/drivers/polytec_codec.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "ascii_text.h"

namespace ldv::drivers::polytec {

namespace {

using ascii::printable;
using ascii::trim;

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = s.find(sep, start);
    out.push_back(
        trim(s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start)));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool istarts(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

}  // namespace

std::string encode(const Request& r) {
  std::string out = r.verb + "," + r.device + "," + std::to_string(r.index) + "," + r.property;
  for (const auto& v : r.values) out += "," + v;
  out += '\n';
  return out;
}

Request get(std::string device, std::string property, int index) {
  return {"Get", std::move(device), index, std::move(property), {}};
}
Request get_dev_info(std::string device, std::string property, int index) {
  return {"GetDevInfo", std::move(device), index, std::move(property), {}};
}
Request set(std::string device, std::string property, std::vector<std::string> values, int index) {
  return {"Set", std::move(device), index, std::move(property), std::move(values)};
}

Result<Request> decode_request(std::string_view line) {
  line = trim(line);
  if (line.empty()) return Status(StatusCode::protocol_error, "empty command line");
  if (!printable(line))
    return Status(StatusCode::protocol_error, "command line has control characters");
  const auto f = split(line, ',');
  if (f.size() < 4)
    return Status(StatusCode::protocol_error,
                  "'" + std::string(line) + "': expected Verb,Device,Index,Property[,Value]");
  Request r;
  r.verb = std::string(f[0]);
  if (r.verb != "Get" && r.verb != "Set" && r.verb != "GetDevInfo")
    return Status(StatusCode::protocol_error, "unknown verb '" + r.verb + "'");
  r.device = std::string(f[1]);
  auto idx = parse_int(f[2]);
  if (!idx || *idx < 0)
    return Status(StatusCode::protocol_error, "bad index '" + std::string(f[2]) + "'");
  r.index = *idx;
  r.property = std::string(f[3]);
  if (r.device.empty() || r.property.empty())
    return Status(StatusCode::protocol_error,
                  "empty device or property in '" + std::string(line) + "'");
  for (std::size_t i = 4; i < f.size(); ++i) r.values.emplace_back(f[i]);
  return r;
}

Reply decode_reply(std::string_view line, std::string_view sent) {
  Reply r;
  line = trim(line);
  r.text = std::string(line);
  if (line.empty()) {
    r.kind = ReplyKind::empty;
    return r;
  }
  if (!printable(line)) {
    r.kind = ReplyKind::error;
    r.text = "<unprintable reply>";
    return r;
  }
  if (!sent.empty() && line == trim(sent)) {
    r.kind = ReplyKind::echo;
    return r;
  }
  if (iequals(line, "OK") || iequals(line, "ACK")) {
    r.kind = ReplyKind::ack;
    return r;
  }
  if (istarts(line, "Err")) {
    r.kind = ReplyKind::error;
    return r;
  }
  r.kind = ReplyKind::value;
  return r;
}

std::optional<int> parse_int(std::string_view text) {
  text = trim(text);
  int v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b == e) return std::nullopt;
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) return std::nullopt;
  return v;
}

std::optional<std::pair<int, int>> parse_int_pair(std::string_view text) {
  const auto f = split(trim(text), ',');
  if (f.size() != 2) return std::nullopt;
  auto a = parse_int(f[0]), b = parse_int(f[1]);
  if (!a || !b) return std::nullopt;
  return std::pair{*a, *b};
}

std::optional<double> parse_velocity_range(std::string_view text) {
  text = trim(text);
  const std::string_view unit = "mm/s/V";
  if (text.size() <= unit.size() || text.substr(text.size() - unit.size()) != unit)
    return std::nullopt;
  std::string_view num = trim(text.substr(0, text.size() - unit.size()));
  double v = 0;
  auto [p, ec] = std::from_chars(num.data(), num.data() + num.size(), v);
  if (ec != std::errc() || p != num.data() + num.size() || !(v > 0) || !std::isfinite(v))
    return std::nullopt;
  return v;
}

std::string format_velocity_range(double mm_s_per_v) {
  char b[32];
  std::snprintf(b, sizeof b, "%gmm/s/V", mm_s_per_v);
  return b;
}

std::optional<AutofocusState> parse_autofocus_result(std::string_view text) {
  text = trim(text);
  if (iequals(text, "Found")) return AutofocusState::found;
  if (iequals(text, "Searching") || iequals(text, "Search") || iequals(text, "Busy"))
    return AutofocusState::searching;
  if (iequals(text, "NotFound") || iequals(text, "Not Found") || iequals(text, "Failed"))
    return AutofocusState::failed;
  if (iequals(text, "Idle") || iequals(text, "None")) return AutofocusState::idle;
  return std::nullopt;
}

std::string format_autofocus_result(AutofocusState state) {
  switch (state) {
    case AutofocusState::found: return "Found";
    case AutofocusState::searching: return "Searching";
    case AutofocusState::failed: return "NotFound";
    case AutofocusState::idle: return "Idle";
  }
  return "Idle";
}

std::string format_span(AutofocusSpan span) {
  switch (span) {
    case AutofocusSpan::full: return "Full";
    case AutofocusSpan::medium: return "Medium";
    case AutofocusSpan::small: return "Small";
  }
  return "Full";
}

std::optional<AutofocusSpan> parse_span(std::string_view text) {
  text = trim(text);
  if (iequals(text, "Full")) return AutofocusSpan::full;
  if (iequals(text, "Medium")) return AutofocusSpan::medium;
  if (iequals(text, "Small")) return AutofocusSpan::small;
  return std::nullopt;
}

}  // namespace ldv::drivers::polytec
