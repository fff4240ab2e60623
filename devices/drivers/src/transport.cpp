#include "ldv/drivers/transport.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>

namespace ldv::drivers {

Bytes to_bytes(const std::string& text) {
  return Bytes(text.begin(), text.end());
}

std::string to_string(const Bytes& bytes) {
  return std::string(bytes.begin(), bytes.end());
}

std::string hex(std::span<const std::uint8_t> bytes) {
  std::string out;
  char b[4];
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(b, sizeof b, "%02X", bytes[i]);
    if (i) out += ' ';
    out += b;
  }
  return out;
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Result<Bytes> FrameReader::next(Transport& transport, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    auto it = std::find(pending_.begin(), pending_.end(), terminator_);
    if (it != pending_.end()) {
      Bytes frame(pending_.begin(), it + 1);
      pending_.erase(pending_.begin(), it + 1);
      return frame;
    }
    if (pending_.size() > max_frame_) {
      const std::size_t n = pending_.size();
      pending_.clear();
      return Status(StatusCode::protocol_error, transport.describe() + ": " + std::to_string(n) +
                                                    " bytes without a terminator (dropped)");
    }
    const double left = timeout_s - seconds_since(t0);
    if (left <= 0.0)
      return Status(StatusCode::timeout, transport.describe() + ": no complete reply within " +
                                             std::to_string(timeout_s) + " s");
    auto got = transport.read_some(512, left);
    if (!got) {
      if (got.status().code() == StatusCode::timeout) continue;  // loop re-checks the deadline
      return got.status();
    }
    pending_.insert(pending_.end(), got->begin(), got->end());
  }
}

std::size_t FrameReader::drain(Transport& transport, double quiet_s, double max_s) {
  std::size_t dropped = pending_.size();
  pending_.clear();
  const auto t0 = std::chrono::steady_clock::now();
  while (seconds_since(t0) < max_s) {
    auto got = transport.read_some(4096, std::min(quiet_s, max_s - seconds_since(t0)));
    if (!got) break;  // quiet (timeout) or closed
    dropped += got->size();
  }
  return dropped;
}

// ---- in-memory pipe ----

namespace {

struct PipeChannel {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Bytes> chunks;  // kept as written, so datagram-like use also works
  bool closed = false;
};

class PipeEnd final : public Transport {
 public:
  PipeEnd(std::string name, std::shared_ptr<PipeChannel> in, std::shared_ptr<PipeChannel> out)
      : name_(std::move(name)), in_(std::move(in)), out_(std::move(out)) {}
  ~PipeEnd() override { close(); }
  std::string describe() const override { return name_; }
  bool is_open() const override { return open_; }
  Status write(std::span<const std::uint8_t> bytes) override {
    std::lock_guard lock(out_->mutex);
    if (!open_ || out_->closed) return {StatusCode::disconnected, name_ + " is closed"};
    out_->chunks.emplace_back(bytes.begin(), bytes.end());
    out_->cv.notify_all();
    return {};
  }
  Result<Bytes> read_some(std::size_t max_bytes, double timeout_s) override {
    std::unique_lock lock(in_->mutex);
    const bool ready = in_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                        [&] { return !in_->chunks.empty() || in_->closed; });
    if (!in_->chunks.empty()) {
      Bytes& front = in_->chunks.front();
      const std::size_t n = std::min(max_bytes, front.size());
      Bytes out(front.begin(), front.begin() + static_cast<std::ptrdiff_t>(n));
      front.erase(front.begin(), front.begin() + static_cast<std::ptrdiff_t>(n));
      if (front.empty()) in_->chunks.pop_front();
      return out;
    }
    if (in_->closed) return Status(StatusCode::disconnected, name_ + ": peer closed");
    (void)ready;
    return Status(StatusCode::timeout, name_ + ": nothing received");
  }
  void flush_input() override {
    std::lock_guard lock(in_->mutex);
    in_->chunks.clear();
  }
  void close() override {
    if (!open_) return;
    open_ = false;
    for (auto* ch : {in_.get(), out_.get()}) {
      std::lock_guard lock(ch->mutex);
      ch->closed = true;
      ch->cv.notify_all();
    }
  }

 private:
  std::string name_;
  std::shared_ptr<PipeChannel> in_, out_;
  bool open_ = true;
};

}  // namespace

std::pair<std::unique_ptr<Transport>, std::unique_ptr<Transport>> make_pipe_pair(
    const std::string& name) {
  auto a_to_b = std::make_shared<PipeChannel>();
  auto b_to_a = std::make_shared<PipeChannel>();
  return {std::make_unique<PipeEnd>(name + " (a)", b_to_a, a_to_b),
          std::make_unique<PipeEnd>(name + " (b)", a_to_b, b_to_a)};
}

}  // namespace ldv::drivers
