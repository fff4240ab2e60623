#include "ldv/drivers/link.h"

namespace ldv::drivers {

std::string to_string(const LinkStats& s) {
  return "requests=" + std::to_string(s.requests) + " timeouts=" + std::to_string(s.timeouts) +
         " protocol_errors=" + std::to_string(s.protocol_errors) +
         " device_errors=" + std::to_string(s.device_errors) +
         " resyncs=" + std::to_string(s.resyncs) + " reconnects=" + std::to_string(s.reconnects) +
         " retries=" + std::to_string(s.retries) + " recovered=" + std::to_string(s.recovered) +
         " failed=" + std::to_string(s.failed) + " limit_events=" + std::to_string(s.limit_events);
}

}  // namespace ldv::drivers
