// Fuzzes the JSON-lines reader used to read session logs back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "ldv/log/session_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)ldv::log::parse_json_lines(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
