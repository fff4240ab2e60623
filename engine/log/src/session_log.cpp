#include "ldv/log/session_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

namespace ldv::log {

SessionLog::~SessionLog() {
  close();
}

std::string SessionLog::open(const std::filesystem::path& path) {
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) return "cannot open session log '" + path.string() + "': " + std::strerror(errno);
  path_ = path;
  terminate_torn_tail();
  return {};
}

void SessionLog::terminate_torn_tail() {
  // A previous session killed mid-write left a line without its newline; end it so the next record
  // does not glue onto it.
  const int rd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (rd < 0) return;
  char last = '\n';
  const off_t size = ::lseek(rd, 0, SEEK_END);
  if (size > 0 && ::pread(rd, &last, 1, size - 1) != 1) last = '\n';
  ::close(rd);
  if (last != '\n') {
    while (::write(fd_, "\n", 1) < 0 && errno == EINTR) {
    }
  }
}

bool SessionLog::is_open() const {
  std::lock_guard lock(mutex_);
  return fd_ >= 0;
}

void SessionLog::close() {
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) {
    ::fsync(fd_);
    ::close(fd_);
    fd_ = -1;
  }
}

bool SessionLog::write(double device_time_s, const std::string& level, const std::string& event,
                       const nlohmann::json& fields) {
  nlohmann::json record = fields.is_object() ? fields : nlohmann::json{{"value", fields}};
  record["t"] = device_time_s;
  record["level"] = level;
  record["event"] = event;
  // Replace invalid UTF-8 rather than throwing: a log must not take the engine down.
  std::string line = record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line.push_back('\n');
  std::lock_guard lock(mutex_);
  if (fd_ < 0) return false;
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  ++records_;
  return true;
}

void SessionLog::sync() {
  std::lock_guard lock(mutex_);
  if (fd_ >= 0) ::fsync(fd_);
}

std::size_t SessionLog::records_written() const {
  std::lock_guard lock(mutex_);
  return records_;
}

JsonLines read_json_lines(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json_lines(text.str());
}

JsonLines parse_json_lines(const std::string& text) {
  JsonLines out;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) {
      out.torn_tail = true;
      break;
    }
    const std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    if (line.empty()) continue;
    try {
      out.records.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      ++out.bad_lines;
    }
  }
  return out;
}

}  // namespace ldv::log
