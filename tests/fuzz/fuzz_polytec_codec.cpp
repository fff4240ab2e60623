// Fuzzes the Polytec OFV-5000 ASCII protocol: requests (emulator side) and replies (driver side).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "ldv/drivers/polytec_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace polytec = ldv::drivers::polytec;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)polytec::decode_request(text);
  (void)polytec::decode_reply(text, "Get,SensorHead,0,Focus");
  (void)polytec::parse_int(text);
  (void)polytec::parse_int_pair(text);
  (void)polytec::parse_velocity_range(text);
  (void)polytec::parse_autofocus_result(text);
  return 0;
}
