#include "ldv/drivers/emulators/emulator.h"

#include <chrono>

namespace ldv::drivers {

Emulator::Emulator(std::string name, std::unique_ptr<Transport> transport,
                   std::shared_ptr<Clock> clock, FaultOptions faults, int link_baud)
    : clock_(std::move(clock)),
      name_(std::move(name)),
      transport_(std::move(transport)),
      faults_(faults),
      link_baud_(link_baud) {
  if (auto* pty = dynamic_cast<PtyMaster*>(transport_.get()))
    endpoint_ = pty->slave_path();
  else if (auto* tcp = dynamic_cast<TcpServer*>(transport_.get()))
    endpoint_ = "127.0.0.1:" + std::to_string(tcp->port());
  else if (auto* udp = dynamic_cast<UdpServer*>(transport_.get()))
    endpoint_ = "127.0.0.1:" + std::to_string(udp->port());
  else
    endpoint_ = transport_ ? transport_->describe() : "";
}

Emulator::~Emulator() {
  stop();
}

void Emulator::start() {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this](std::stop_token st) { run(st); });
}

void Emulator::stop() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
}

EmulatorStats Emulator::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

bool Emulator::sleep_real(double s, const std::stop_token& stop) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (std::chrono::steady_clock::now() < until) {
    if (stop.stop_requested()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void Emulator::charge_link_time(std::size_t bytes) {
  if (link_baud_ > 0 && clock_ && bytes > 0)
    clock_->sleep_for(static_cast<double>(bytes) * 10.0 / static_cast<double>(link_baud_));
}

std::vector<Bytes> Emulator::damage(std::vector<Bytes> replies, FaultKind kind) {
  if (replies.empty()) return replies;
  switch (kind) {
    case FaultKind::truncate: {
      // Keep the first half of the last packet, without its terminator.
      Bytes& last = replies.back();
      last.resize(last.size() / 2);
      return replies;
    }
    case FaultKind::corrupt: {
      // 0xA5 is neither printable ASCII nor a VISCA nibble: every decoder here can tell.
      Bytes& last = replies.back();
      if (!last.empty()) last[last.size() > 2 ? (last.size() - 1) / 2 : 0] = 0xA5;
      return replies;
    }
    default: return replies;
  }
}

void Emulator::run(std::stop_token stop) {
  Bytes buffer;
  bool had_client = false;
  auto* tcp = dynamic_cast<TcpServer*>(transport_.get());
  double silent_until = -1.0;
  const auto t0 = std::chrono::steady_clock::now();
  auto now_real = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  while (!stop.stop_requested()) {
    auto got = transport_->read_some(4096, 0.05);
    if (tcp && tcp->has_client() != had_client) {
      had_client = tcp->has_client();
      if (had_client) {
        buffer.clear();
        std::lock_guard lock(stats_mutex_);
        ++stats_.connections;
      }
      if (had_client) {
        std::lock_guard lock(state_mutex_);
        on_connect();
      }
    }
    if (!got) {
      if (got.status().code() == StatusCode::disconnected && !tcp) sleep_real(0.05, stop);
      continue;
    }
    if (silent_until > 0.0) {
      if (now_real() < silent_until) continue;  // the device is "unplugged": bytes are lost
      silent_until = -1.0;
      buffer.clear();
      std::lock_guard lock(state_mutex_);
      on_silence_end();
    }
    if (transport_->is_datagram()) {
      buffer = *got;
    } else {
      buffer.insert(buffer.end(), got->begin(), got->end());
    }
    for (;;) {
      auto request = next_request(buffer);
      if (!request) break;
      charge_link_time(request->size());
      std::vector<Bytes> replies;
      {
        std::lock_guard lock(state_mutex_);
        replies = handle(*request);
      }
      {
        std::lock_guard lock(stats_mutex_);
        ++stats_.requests;
      }
      if (replies.empty()) continue;
      const auto fault = faults_.next();
      if (fault) {
        if (*fault == FaultKind::drop) continue;
        if (*fault == FaultKind::disconnect) {
          if (tcp) {
            tcp->drop_client();
            had_client = false;
          } else {
            silent_until = now_real() + faults_.options().silence_s;
          }
          buffer.clear();
          break;
        }
        if (*fault == FaultKind::delay && !sleep_real(faults_.options().delay_s, stop)) return;
        replies = damage(std::move(replies), *fault);
      }
      Bytes extra;
      {
        std::lock_guard lock(state_mutex_);
        extra = unsolicited();
      }
      if (!extra.empty()) (void)transport_->write(extra);
      std::size_t bytes = 0;
      for (const auto& r : replies) {
        bytes += r.size();
        (void)transport_->write(r);
      }
      charge_link_time(bytes);
      std::lock_guard lock(stats_mutex_);
      stats_.replies += replies.size();
    }
    if (buffer.size() > 65536) buffer.clear();  // garbage without terminators
  }
}

}  // namespace ldv::drivers
