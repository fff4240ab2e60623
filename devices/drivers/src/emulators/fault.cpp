#include "ldv/drivers/emulators/fault.h"

namespace ldv::drivers {

const char* to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::drop: return "drop";
    case FaultKind::delay: return "delay";
    case FaultKind::truncate: return "truncate";
    case FaultKind::corrupt: return "corrupt";
    case FaultKind::disconnect: return "disconnect";
  }
  return "?";
}

std::optional<FaultKind> parse_fault(const std::string& name) {
  for (auto k : kAllFaults)
    if (name == to_string(k)) return k;
  return std::nullopt;
}

void FaultInjector::inject_next(FaultKind kind) {
  std::lock_guard lock(mutex_);
  queue_.push_back(kind);
}

std::optional<FaultKind> FaultInjector::next() {
  std::lock_guard lock(mutex_);
  std::optional<FaultKind> k;
  if (!queue_.empty()) {
    k = queue_.front();
    queue_.pop_front();
  } else if (options_.probability > 0.0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng_) < options_.probability) {
      std::uniform_int_distribution<std::size_t> pick(0, kAllFaults.size() - 1);
      k = kAllFaults[pick(rng_)];
    }
  }
  if (k) ++counts_[static_cast<std::size_t>(*k)];
  return k;
}

std::uint64_t FaultInjector::injected() const {
  std::lock_guard lock(mutex_);
  std::uint64_t n = 0;
  for (auto c : counts_) n += c;
  return n;
}

std::uint64_t FaultInjector::injected(FaultKind kind) const {
  std::lock_guard lock(mutex_);
  return counts_[static_cast<std::size_t>(kind)];
}

void FaultInjector::set_probability(double p) {
  std::lock_guard lock(mutex_);
  options_.probability = p;
}

}  // namespace ldv::drivers
