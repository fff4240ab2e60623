// Fuzzes the device configuration loader; errors come back as a Status, never as a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "ldv/drivers/device_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)ldv::drivers::parse_device_config(text, "fuzz.json");
  return 0;
}
