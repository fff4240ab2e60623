#pragma once
// Text helpers shared by the line-based ASCII protocol codecs (Polytec, PTU): a device reply is
// trimmed of the transport's whitespace and refused when it holds bytes no such device sends.
#include <string_view>

namespace ldv::drivers::ascii {

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Printable 7-bit ASCII only.
inline bool printable(std::string_view s) {
  for (unsigned char c : s)
    if (c < 0x20 || c > 0x7E) return false;
  return true;
}

}  // namespace ldv::drivers::ascii
