// Fuzzes VISCA packets (serial framing and VISCA-over-IP datagrams) in both directions.
#include <cstddef>
#include <cstdint>
#include <span>

#include "ldv/drivers/visca_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  namespace visca = ldv::drivers::visca;
  (void)visca::decode_command(bytes);
  (void)visca::decode_reply(bytes);
  (void)visca::decode_ip(bytes);
  (void)visca::decode_pan_tilt_payload(bytes);
  (void)visca::decode_zoom_payload(bytes);
  return 0;
}
