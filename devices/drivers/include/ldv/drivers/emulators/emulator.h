#pragma once
// The device side of a protocol, served on a transport (a pseudo-terminal master, a loopback TCP
// or UDP server, or one end of a pipe) by a thread, on top of any implementation of the
// devices/core interfaces (the simulator in practice). Replies may carry injected faults.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ldv/devices/clock.h"
#include "ldv/drivers/emulators/fault.h"
#include "ldv/drivers/transport.h"

namespace ldv::drivers {

struct EmulatorStats {
  std::uint64_t requests = 0;
  std::uint64_t malformed_requests = 0;
  std::uint64_t replies = 0;
  std::uint64_t connections = 0;
};

class Emulator {
 public:
  // `link_baud` > 0 charges each request and reply its serial transmission time (10 bits per byte)
  // on the clock, the only time the protocol itself adds.
  Emulator(std::string name, std::unique_ptr<Transport> transport, std::shared_ptr<Clock> clock,
           FaultOptions faults, int link_baud);
  virtual ~Emulator();
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;

  void start();
  void stop();
  const std::string& name() const { return name_; }
  FaultInjector& faults() { return faults_; }
  EmulatorStats stats() const;
  // Where a driver connects: the pty's slave path, or "127.0.0.1:port".
  std::string endpoint() const { return endpoint_; }
  Transport& transport() { return *transport_; }

 protected:
  // Splits the next request out of `buffer` (consuming it); empty if incomplete. Datagram
  // transports give each datagram whole.
  virtual std::optional<Bytes> next_request(Bytes& buffer) = 0;
  // The reply packets for one request (empty: no reply, e.g. a Set without acknowledgement).
  virtual std::vector<Bytes> handle(const Bytes& request) = 0;
  // How a fault damages one reply (default: byte-level damage for each kind).
  virtual std::vector<Bytes> damage(std::vector<Bytes> replies, FaultKind kind);
  // A new TCP client: protocol state that belongs to a connection resets (echo, sequence).
  virtual void on_connect() {}
  // The device came back after a "disconnect" on a transport that cannot close (pty/UDP).
  virtual void on_silence_end() {}
  virtual Bytes unsolicited() { return {}; }  // sent before the next reply (PTU !P / !T)
  void set_endpoint(std::string e) { endpoint_ = std::move(e); }
  std::shared_ptr<Clock> clock_;
  mutable std::mutex state_mutex_;  // guards the protocol state and the backing device

 private:
  void run(std::stop_token stop);
  bool sleep_real(double s, const std::stop_token& stop);
  void charge_link_time(std::size_t bytes);

  std::string name_;
  std::unique_ptr<Transport> transport_;
  FaultInjector faults_;
  int link_baud_;
  std::string endpoint_;
  mutable std::mutex stats_mutex_;
  EmulatorStats stats_;
  std::jthread thread_;
};

}  // namespace ldv::drivers
