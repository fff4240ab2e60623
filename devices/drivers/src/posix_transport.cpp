// POSIX transports: serial ports (termios), TCP and UDP sockets, pseudo-terminals. All reads go
// through poll() with a timeout.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "ldv/drivers/transport.h"

namespace ldv::drivers {

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

int timeout_ms(double timeout_s) {
  if (!(timeout_s > 0.0)) return 0;
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}

// Waits for fd to become readable. ok, timeout or io_error.
Status wait_readable(int fd, double timeout_s, const std::string& what) {
  pollfd p{fd, POLLIN, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms(timeout_s));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return {StatusCode::io_error, what + ": poll: " + errno_text()};
    if (r == 0) return {StatusCode::timeout, what + ": nothing received"};
    return {};
  }
}

Status write_all(int fd, std::span<const std::uint8_t> bytes, const std::string& what,
                 int flags_for_send = -1) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = flags_for_send >= 0
                          ? ::send(fd, bytes.data() + done, bytes.size() - done, flags_for_send)
                          : ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, 1000) <= 0) return {StatusCode::timeout, what + ": write blocked"};
      continue;
    }
    if (n < 0) {
      const bool gone = errno == EPIPE || errno == ECONNRESET || errno == EIO;
      return {gone ? StatusCode::disconnected : StatusCode::io_error,
              what + ": write: " + errno_text()};
    }
    done += static_cast<std::size_t>(n);
  }
  return {};
}

Result<Bytes> read_fd(int fd, std::size_t max_bytes, double timeout_s, const std::string& what) {
  if (fd < 0) return Status(StatusCode::disconnected, what + " is closed");
  if (Status s = wait_readable(fd, timeout_s, what); !s.ok()) return s;
  Bytes buf(std::max<std::size_t>(max_bytes, 1));
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
      return Status(StatusCode::timeout, what + ": nothing received");
    if (n < 0) {
      const bool gone = errno == EIO || errno == ECONNRESET;
      return Status(gone ? StatusCode::disconnected : StatusCode::io_error,
                    what + ": read: " + errno_text());
    }
    if (n == 0) return Status(StatusCode::disconnected, what + ": peer closed the connection");
    buf.resize(static_cast<std::size_t>(n));
    return buf;
  }
}

void drain_fd(int fd) {
  if (fd < 0) return;
  std::uint8_t buf[1024];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0 || !(p.revents & POLLIN)) return;
    if (::read(fd, buf, sizeof buf) <= 0) return;
  }
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: return 0;
  }
}

// Raw 8N1 without flow control; reads return whatever is there (VMIN=0, VTIME=0) and poll()
// provides the timeout.
Status configure_raw(int fd, int baud, const std::string& what) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    return {StatusCode::io_error, what + ": tcgetattr: " + errno_text()};
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (baud > 0) {
    const speed_t sp = baud_constant(baud);
    if (sp == 0)
      return {StatusCode::invalid_argument,
              what + ": unsupported baud rate " + std::to_string(baud)};
    ::cfsetispeed(&tio, sp);
    ::cfsetospeed(&tio, sp);
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0)
    return {StatusCode::io_error, what + ": tcsetattr: " + errno_text()};
  ::tcflush(fd, TCIOFLUSH);
  return {};
}

class SerialPort final : public Transport {
 public:
  SerialPort(int fd, SerialSettings s) : fd_(fd), settings_(std::move(s)) {}
  ~SerialPort() override { close(); }
  std::string describe() const override {
    return "serial " + settings_.path + " " + std::to_string(settings_.baud) + " 8N1";
  }
  bool is_open() const override { return fd_ >= 0; }
  Status write(std::span<const std::uint8_t> bytes) override {
    if (fd_ < 0) return {StatusCode::disconnected, describe() + " is closed"};
    return write_all(fd_, bytes, describe());
  }
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override {
    return read_fd(fd_, max_bytes, timeout_s, describe());
  }
  void flush_input() override {
    if (fd_ < 0) return;
    ::tcflush(fd_, TCIFLUSH);
    drain_fd(fd_);
  }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
  SerialSettings settings_;
};

Result<int> connect_socket(const std::string& host, int port, int type, double timeout_s,
                           const std::string& what) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = type;
  addrinfo* res = nullptr;
  const std::string port_text = std::to_string(port);
  if (const int rc = ::getaddrinfo(host.c_str(), port_text.c_str(), &hints, &res); rc != 0)
    return Status(StatusCode::invalid_argument,
                  what + ": cannot resolve '" + host + "': " + gai_strerror(rc));
  const int fd = ::socket(res->ai_family, res->ai_socktype | SOCK_CLOEXEC, res->ai_protocol);
  if (fd < 0) {
    ::freeaddrinfo(res);
    return Status(StatusCode::io_error, what + ": socket: " + errno_text());
  }
  const int flags = ::fcntl(fd, F_GETFL);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  int rc = ::connect(fd, res->ai_addr, res->ai_addrlen);
  ::freeaddrinfo(res);
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    rc = ::poll(&p, 1, timeout_ms(timeout_s));
    if (rc <= 0) {
      ::close(fd);
      return Status(StatusCode::timeout, what + ": connect timed out");
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      ::close(fd);
      return Status(StatusCode::disconnected, what + ": connect: " + std::strerror(err));
    }
  } else if (rc != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::disconnected, what + ": connect: " + e);
  }
  if (type == SOCK_STREAM) {
    int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  return fd;
}

class SocketClient final : public Transport {
 public:
  SocketClient(int fd, std::string host, int port, bool udp, double connect_timeout_s)
      : fd_(fd),
        host_(std::move(host)),
        port_(port),
        udp_(udp),
        connect_timeout_s_(connect_timeout_s) {}
  ~SocketClient() override { close(); }
  std::string describe() const override {
    return std::string(udp_ ? "udp " : "tcp ") + host_ + ":" + std::to_string(port_);
  }
  bool is_open() const override { return fd_ >= 0; }
  bool is_datagram() const override { return udp_; }
  Status write(std::span<const std::uint8_t> bytes) override {
    if (fd_ < 0) return {StatusCode::disconnected, describe() + " is closed"};
    if (udp_) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), 0);
      if (n < 0) return {StatusCode::io_error, describe() + ": send: " + errno_text()};
      return {};
    }
    Status s = write_all(fd_, bytes, describe(), MSG_NOSIGNAL);
    if (s.code() == StatusCode::disconnected) close();
    return s;
  }
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override {
    if (udp_) {
      if (fd_ < 0) return Status(StatusCode::disconnected, describe() + " is closed");
      if (Status s = wait_readable(fd_, timeout_s, describe()); !s.ok()) return s;
      Bytes buf(65536);
      const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
        return Status(StatusCode::timeout, describe() + ": nothing received");
      // ECONNREFUSED: nobody listens on the port (an ICMP came back); report it as a timeout of
      // this request, as a camera that is off would look.
      if (n < 0 && errno == ECONNREFUSED)
        return Status(StatusCode::timeout, describe() + ": connection refused (no listener)");
      if (n < 0) return Status(StatusCode::io_error, describe() + ": recv: " + errno_text());
      buf.resize(std::min(static_cast<std::size_t>(n), std::max<std::size_t>(max_bytes, 1)));
      return buf;
    }
    auto r = read_fd(fd_, max_bytes, timeout_s, describe());
    if (!r && r.status().code() == StatusCode::disconnected) close();
    return r;
  }
  void flush_input() override { drain_fd(fd_); }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  Status reopen() override {
    close();
    auto fd = connect_socket(host_, port_, udp_ ? SOCK_DGRAM : SOCK_STREAM, connect_timeout_s_,
                             describe());
    if (!fd) return fd.status();
    fd_ = *fd;
    return {};
  }

 private:
  int fd_;
  std::string host_;
  int port_;
  bool udp_;
  double connect_timeout_s_;
};

}  // namespace

Result<std::unique_ptr<Transport>> open_serial(const SerialSettings& settings) {
  const std::string what = "serial " + settings.path;
  const int fd = ::open(settings.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status(StatusCode::disconnected, what + ": open: " + errno_text());
  if (Status s = configure_raw(fd, settings.baud, what); !s.ok()) {
    ::close(fd);
    return s;
  }
  return std::unique_ptr<Transport>(std::make_unique<SerialPort>(fd, settings));
}

Result<std::unique_ptr<Transport>> open_tcp(const std::string& host, int port,
                                            double connect_timeout_s) {
  const std::string what = "tcp " + host + ":" + std::to_string(port);
  auto fd = connect_socket(host, port, SOCK_STREAM, connect_timeout_s, what);
  if (!fd) return fd.status();
  return std::unique_ptr<Transport>(
      std::make_unique<SocketClient>(*fd, host, port, false, connect_timeout_s));
}

Result<std::unique_ptr<Transport>> open_udp(const std::string& host, int port) {
  const std::string what = "udp " + host + ":" + std::to_string(port);
  auto fd = connect_socket(host, port, SOCK_DGRAM, 1.0, what);
  if (!fd) return fd.status();
  return std::unique_ptr<Transport>(std::make_unique<SocketClient>(*fd, host, port, true, 1.0));
}

// ---- pseudo-terminal ----

PtyMaster::PtyMaster(int fd, int slave_keepalive_fd, std::string slave_path)
    : fd_(fd), slave_keepalive_fd_(slave_keepalive_fd), slave_path_(std::move(slave_path)) {}

Result<std::unique_ptr<PtyMaster>> PtyMaster::open() {
  const int fd = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0) return Status(StatusCode::io_error, std::string("posix_openpt: ") + errno_text());
  if (::grantpt(fd) != 0 || ::unlockpt(fd) != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::io_error, "grantpt/unlockpt: " + e);
  }
  char name[128];
  if (::ptsname_r(fd, name, sizeof name) != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::io_error, "ptsname: " + e);
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  // Keep one slave descriptor open in raw mode: otherwise the master reads EIO whenever no driver
  // has the port open, and the line discipline would echo and translate bytes.
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::io_error, std::string("open ") + name + ": " + e);
  }
  if (Status s = configure_raw(slave, 0, std::string("pty ") + name); !s.ok()) {
    ::close(slave);
    ::close(fd);
    return s;
  }
  return std::unique_ptr<PtyMaster>(new PtyMaster(fd, slave, name));
}

PtyMaster::~PtyMaster() {
  close();
}

Status PtyMaster::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return {StatusCode::disconnected, describe() + " is closed"};
  return write_all(fd_, bytes, describe());
}

Result<Bytes> PtyMaster::read_some(std::size_t max_bytes, double timeout_s) {
  return read_fd(fd_, max_bytes, timeout_s, describe());
}

void PtyMaster::flush_input() {
  drain_fd(fd_);
}

void PtyMaster::close() {
  if (fd_ >= 0) ::close(fd_);
  if (slave_keepalive_fd_ >= 0) ::close(slave_keepalive_fd_);
  fd_ = slave_keepalive_fd_ = -1;
}

// ---- TCP server ----

Result<std::unique_ptr<TcpServer>> TcpServer::listen(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status(StatusCode::io_error, std::string("socket: ") + errno_text());
  int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::io_error, "tcp 127.0.0.1:" + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  return std::unique_ptr<TcpServer>(new TcpServer(fd, ntohs(addr.sin_port)));
}

TcpServer::~TcpServer() {
  close();
}

std::string TcpServer::describe() const {
  return "tcp server 127.0.0.1:" + std::to_string(port_);
}

bool TcpServer::accept_client(double timeout_s) {
  if (listen_fd_ < 0) return false;
  if (!wait_readable(listen_fd_, timeout_s, describe()).ok()) return false;
  const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (c < 0) return false;
  int one = 1;
  ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  client_fd_ = c;
  if (!greeting_.empty()) (void)Transport::write(greeting_);
  return true;
}

Status TcpServer::write(std::span<const std::uint8_t> bytes) {
  if (client_fd_ < 0) return {StatusCode::disconnected, describe() + ": no client"};
  Status s = write_all(client_fd_, bytes, describe(), MSG_NOSIGNAL);
  if (s.code() == StatusCode::disconnected) drop_client();
  return s;
}

Result<Bytes> TcpServer::read_some(std::size_t max_bytes, double timeout_s) {
  if (client_fd_ < 0 && !accept_client(timeout_s))
    return Status(StatusCode::timeout, describe() + ": no client");
  auto r = read_fd(client_fd_, max_bytes, timeout_s, describe());
  if (!r && r.status().code() == StatusCode::disconnected) drop_client();
  return r;
}

void TcpServer::drop_client() {
  if (client_fd_ >= 0) ::close(client_fd_);
  client_fd_ = -1;
}

void TcpServer::close() {
  drop_client();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
}

// ---- UDP server ----

Result<std::unique_ptr<UdpServer>> UdpServer::bind(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return Status(StatusCode::io_error, std::string("socket: ") + errno_text());
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status(StatusCode::io_error, "udp 127.0.0.1:" + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  return std::unique_ptr<UdpServer>(new UdpServer(fd, ntohs(addr.sin_port)));
}

UdpServer::~UdpServer() {
  close();
}

std::string UdpServer::describe() const {
  return "udp server 127.0.0.1:" + std::to_string(port_);
}

Status UdpServer::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return {StatusCode::disconnected, describe() + " is closed"};
  if (!has_peer_) return {StatusCode::disconnected, describe() + ": nobody to reply to"};
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0,
                             reinterpret_cast<const sockaddr*>(peer_), peer_len_);
  if (n < 0) return {StatusCode::io_error, describe() + ": sendto: " + errno_text()};
  return {};
}

Result<Bytes> UdpServer::read_some(std::size_t max_bytes, double timeout_s) {
  if (fd_ < 0) return Status(StatusCode::disconnected, describe() + " is closed");
  if (Status s = wait_readable(fd_, timeout_s, describe()); !s.ok()) return s;
  Bytes buf(65536);
  sockaddr_storage from{};
  socklen_t len = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return Status(StatusCode::timeout, describe() + ": nothing received");
  static_assert(sizeof(sockaddr_storage) <= sizeof(peer_));
  std::memcpy(peer_, &from, len);
  peer_len_ = len;
  has_peer_ = true;
  buf.resize(std::min(static_cast<std::size_t>(n), std::max<std::size_t>(max_bytes, 1)));
  return buf;
}

void UdpServer::flush_input() {
  drain_fd(fd_);
}

void UdpServer::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace ldv::drivers
