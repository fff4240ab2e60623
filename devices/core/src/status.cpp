#include "ldv/devices/status.h"

namespace ldv {

const char* to_string(StatusCode code) {
  switch (code) {
    case StatusCode::ok: return "ok";
    case StatusCode::timeout: return "timeout";
    case StatusCode::invalid_argument: return "invalid argument";
    case StatusCode::out_of_range: return "out of range";
    case StatusCode::device_error: return "device error";
    case StatusCode::protocol_error: return "protocol error";
    case StatusCode::disconnected: return "disconnected";
    case StatusCode::busy: return "busy";
    case StatusCode::cancelled: return "cancelled";
    case StatusCode::not_supported: return "not supported";
    case StatusCode::io_error: return "i/o error";
  }
  return "unknown";
}

std::string Status::to_string() const {
  if (ok()) return "ok";
  return std::string(ldv::to_string(code_)) + ": " + message_;
}

}  // namespace ldv
