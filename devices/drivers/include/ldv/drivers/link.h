#pragma once
// What every driver shares: how long to wait for a reply, how often to retry, and counters of
// what happened on the line (read by `ldv-engine devices probe` and `ldv-bench drivers`).
#include <cstdint>
#include <string>

namespace ldv::drivers {

struct LinkOptions {
  double reply_timeout_s = 0.5;  // real time for one reply to arrive
  int retries = 2;               // extra attempts after a timeout / garbled reply / disconnect
  // After a failed attempt the line is drained until it has been quiet this long (catches late
  // replies so they are not taken for the answer to the next request), at most drain_max_s.
  double drain_quiet_s = 0.5;
  double drain_max_s = 2.0;
};

struct LinkStats {
  std::uint64_t requests = 0;         // request packets written, retries included
  std::uint64_t timeouts = 0;         // attempts that got no (complete) reply in time
  std::uint64_t protocol_errors = 0;  // garbled, truncated or unexpected replies
  std::uint64_t device_errors = 0;    // the device answered with an error
  std::uint64_t resyncs = 0;          // lines/packets skipped or drained to resynchronise
  std::uint64_t reconnects = 0;
  std::uint64_t retries = 0;
  std::uint64_t recovered = 0;     // requests that failed at least once and then succeeded
  std::uint64_t failed = 0;        // requests that failed after every retry
  std::uint64_t limit_events = 0;  // asynchronous limit notices (PTU !P / !T)
};

std::string to_string(const LinkStats& stats);

}  // namespace ldv::drivers
