#include "ldv/drivers/ptu_codec.h"

#include <cctype>
#include <charconv>
#include <vector>

#include "ascii_text.h"

namespace ldv::drivers::ptu {

namespace {

using ascii::printable;
using ascii::trim;

std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

std::string encode(std::string_view op, std::optional<long> argument) {
  std::string out(op);
  if (argument) out += std::to_string(*argument);
  out += ' ';
  return out;
}

Reply decode_line(std::string_view line) {
  Reply r;
  line = trim(line);
  // Asynchronous limit notices: "!P" / "!T" alone or glued in front of the next reply. Error
  // messages always have a space after the '!', so "!P..." cannot be one.
  while (line.size() >= 2 && line[0] == '!' && (line[1] == 'P' || line[1] == 'T') &&
         (line.size() == 2 || line[2] == '*' || line[2] == '!' || line[2] == ' ')) {
    r.limit = line[1] == 'P' ? LimitEvent::pan : LimitEvent::tilt;
    line = trim(line.substr(2));
  }
  if (line.empty() || !printable(line)) {
    r.kind = ReplyKind::noise;
    if (!line.empty()) r.text = "<unprintable>";
    return r;
  }
  if (line[0] == '*') {
    const std::string_view rest = trim(line.substr(1));
    r.kind = rest.empty() ? ReplyKind::ok : ReplyKind::value;
    r.text = std::string(rest);
    return r;
  }
  if (line[0] == '!') {
    r.kind = ReplyKind::error;
    r.text = std::string(trim(line.substr(1)));
    return r;
  }
  r.kind = ReplyKind::noise;
  r.text = std::string(line);
  return r;
}

std::optional<long> parse_count(std::string_view value) {
  const auto toks = tokens(trim(value));
  for (auto it = toks.rbegin(); it != toks.rend(); ++it) {
    long v = 0;
    const char* b = it->data();
    const char* e = b + it->size();
    if (b != e && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec == std::errc() && p == e) return v;
  }
  return std::nullopt;
}

std::optional<double> parse_real(std::string_view value) {
  const auto toks = tokens(trim(value));
  for (auto tok : toks) {
    double v = 0;
    const char* b = tok.data();
    const char* e = b + tok.size();
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec == std::errc() && p == e) return v;
  }
  return std::nullopt;
}

Command decode_command(std::string_view token) {
  Command c;
  token = trim(token);
  std::size_t i = 0;
  while (i < token.size() && std::isalpha(static_cast<unsigned char>(token[i]))) {
    c.op += static_cast<char>(std::toupper(static_cast<unsigned char>(token[i])));
    ++i;
  }
  if (c.op.empty()) {
    c.malformed = true;
    return c;
  }
  if (i < token.size()) {
    long v = 0;
    const char* b = token.data() + i;
    const char* e = token.data() + token.size();
    if (*b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e)
      c.malformed = true;
    else
      c.argument = v;
  }
  return c;
}

}  // namespace ldv::drivers::ptu
