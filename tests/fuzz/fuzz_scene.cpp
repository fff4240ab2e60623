// Fuzzes the scene loader. Bad scenes are reported by exception (SceneError, "file:field: ...");
// anything else - a crash, a sanitizer report, an abort - is a bug.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "ldv/sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)ldv::sim::parse_scene(text, "fuzz.json");
  } catch (const std::exception&) {
  }
  return 0;
}
