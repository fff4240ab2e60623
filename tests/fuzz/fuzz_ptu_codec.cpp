// Fuzzes the PTU ASCII protocol: replies as the driver decodes them, commands as the emulator does.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "ldv/drivers/ptu_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)ldv::drivers::ptu::decode_line(text);
  (void)ldv::drivers::ptu::decode_command(text);
  (void)ldv::drivers::ptu::parse_count(text);
  (void)ldv::drivers::ptu::parse_real(text);
  return 0;
}
