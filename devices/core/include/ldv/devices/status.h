#pragma once
// Every device call returns an explicit status with a message (never throws across the interface).
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ldv {

enum class StatusCode {
  ok,
  timeout,           // no answer in time
  invalid_argument,  // the request itself is malformed (NaN, wrong type)
  out_of_range,      // beyond the device's limits; refused before sending
  device_error,      // the device answered with an error
  protocol_error,    // the answer could not be parsed / desynchronised stream
  disconnected,      // transport closed or never opened
  busy,              // another request is in flight, or the device is moving
  cancelled,         // stopped by a stop token
  not_supported,     // this device cannot do that
  io_error,          // file or OS error
};

const char* to_string(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status ok_status() { return {}; }

  bool ok() const { return code_ == StatusCode::ok; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string to_string() const;  // "timeout: PTU did not answer 'PP' within 0.5 s"

 private:
  StatusCode code_ = StatusCode::ok;
  std::string message_;
};

// A value or a non-ok status.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT(implicit)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(implicit)
    if (status_.ok())
      status_ = Status(StatusCode::invalid_argument, "Result built from ok status without value");
  }
  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }
  T value_or(T fallback) const { return value_ ? *value_ : std::move(fallback); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace ldv
