#pragma once
// Byte-stream transports under the protocol codecs: a POSIX serial port (termios), TCP, UDP and an
// in-memory pipe. Every read has a timeout; the protocol layer never blocks forever. Transports
// are not thread-safe: one owner (a driver, or an emulator) talks through each.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ldv/devices/status.h"

namespace ldv::drivers {

using Bytes = std::vector<std::uint8_t>;

Bytes to_bytes(const std::string& text);
std::string to_string(const Bytes& bytes);
// "81 01 06 02 FF" for logs and error messages.
std::string hex(std::span<const std::uint8_t> bytes);

class Transport {
 public:
  virtual ~Transport() = default;
  // "serial /dev/ttyUSB0 9600 8N1", "tcp 127.0.0.1:4000", ...
  virtual std::string describe() const = 0;
  virtual bool is_open() const = 0;
  virtual Status write(std::span<const std::uint8_t> bytes) = 0;
  // Waits up to timeout_s for at least one byte (or one datagram for UDP) and returns what came,
  // at most max_bytes. timeout if nothing came; disconnected if the peer closed.
  virtual Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) = 0;
  // Drops everything already received but not yet read (tcflush for serial).
  virtual void flush_input() = 0;
  virtual void close() = 0;
  // Opens again after a disconnect (TCP reconnects; others may not support it).
  virtual Status reopen() { return {StatusCode::not_supported, describe() + " cannot reopen"}; }
  // True for message-preserving transports (UDP): each read_some returns one whole datagram.
  virtual bool is_datagram() const { return false; }

  Status write(const std::string& text) {
    const Bytes b = to_bytes(text);
    return write(std::span<const std::uint8_t>(b));
  }
  Status write(const Bytes& bytes) { return write(std::span<const std::uint8_t>(bytes)); }
};

// Reads bytes from a transport and splits them into frames ending with a terminator byte.
// Holds the partial frame between calls; drain() forgets it (resynchronisation).
class FrameReader {
 public:
  explicit FrameReader(std::uint8_t terminator, std::size_t max_frame = 4096)
      : terminator_(terminator), max_frame_(max_frame) {}
  // The next frame including its terminator, waiting up to timeout_s in total.
  // protocol_error if a frame grows past max_frame without a terminator (the excess is dropped).
  Result<Bytes> next(Transport& transport, double timeout_s);
  // Discards the partial frame and everything that arrives until the line is quiet for quiet_s
  // (at most max_s). Returns the number of bytes discarded.
  std::size_t drain(Transport& transport, double quiet_s, double max_s);
  void clear() { pending_.clear(); }
  std::size_t pending_bytes() const { return pending_.size(); }

 private:
  std::uint8_t terminator_;
  std::size_t max_frame_;
  Bytes pending_;
};

// A connected pair of in-memory transports: what one writes the other reads.
std::pair<std::unique_ptr<Transport>, std::unique_ptr<Transport>> make_pipe_pair(
    const std::string& name = "pipe");

struct SerialSettings {
  std::string path;  // /dev/ttyUSB0, or a pseudo-terminal's slave path
  int baud = 9600;   // 8N1, no flow control
};
// Opens and configures a serial port (raw mode, 8N1, no flow control, the given baud rate).
Result<std::unique_ptr<Transport>> open_serial(const SerialSettings& settings);

// A TCP client; reopen() reconnects to the same address.
Result<std::unique_ptr<Transport>> open_tcp(const std::string& host, int port,
                                            double connect_timeout_s = 2.0);
// A connected UDP socket; every write is one datagram, every read_some returns one datagram.
Result<std::unique_ptr<Transport>> open_udp(const std::string& host, int port);

// Server ends for the emulators (bound to 127.0.0.1 only).

// A pseudo-terminal master (posix_openpt); slave_path() is what a driver opens as a serial port.
class PtyMaster final : public Transport {
 public:
  using Transport::write;
  static Result<std::unique_ptr<PtyMaster>> open();
  ~PtyMaster() override;
  const std::string& slave_path() const { return slave_path_; }
  std::string describe() const override { return "pty " + slave_path_; }
  bool is_open() const override { return fd_ >= 0; }
  Status write(std::span<const std::uint8_t> bytes) override;
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override;
  void flush_input() override;
  void close() override;

 private:
  PtyMaster(int fd, int slave_keepalive_fd, std::string slave_path);
  int fd_ = -1;
  int slave_keepalive_fd_ = -1;  // keeps the slave side open so the master never sees EIO
  std::string slave_path_;
};

// A TCP listener on 127.0.0.1 serving one client at a time. read_some/write act on the current
// client; a read with no client waits for one to connect (within the timeout).
class TcpServer final : public Transport {
 public:
  using Transport::write;
  static Result<std::unique_ptr<TcpServer>> listen(int port = 0);  // 0: an ephemeral port
  ~TcpServer() override;
  int port() const { return port_; }
  bool has_client() const { return client_fd_ >= 0; }
  // Called with each new client before anything else (the PTU's banner).
  void set_on_connect(std::string greeting) { greeting_ = std::move(greeting); }
  std::string describe() const override;
  bool is_open() const override { return listen_fd_ >= 0; }
  Status write(std::span<const std::uint8_t> bytes) override;
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override;
  void flush_input() override {}
  // Drops the current client (a disconnect); the listener stays open.
  void drop_client();
  void close() override;

 private:
  TcpServer(int fd, int port) : listen_fd_(fd), port_(port) {}
  bool accept_client(double timeout_s);
  int listen_fd_ = -1;
  int client_fd_ = -1;
  int port_ = 0;
  std::string greeting_;
};

// A UDP socket bound to 127.0.0.1 that replies to whoever sent the last datagram.
class UdpServer final : public Transport {
 public:
  using Transport::write;
  static Result<std::unique_ptr<UdpServer>> bind(int port = 0);
  ~UdpServer() override;
  int port() const { return port_; }
  std::string describe() const override;
  bool is_open() const override { return fd_ >= 0; }
  Status write(std::span<const std::uint8_t> bytes) override;
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override;
  void flush_input() override;
  void close() override;
  bool is_datagram() const override { return true; }

 private:
  UdpServer(int fd, int port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  int port_ = 0;
  bool has_peer_ = false;
  unsigned char peer_[128] = {};  // sockaddr_storage of the last sender
  unsigned peer_len_ = 0;
};

}  // namespace ldv::drivers
