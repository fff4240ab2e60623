#pragma once
// Session log in JSON lines. Each record is serialised first and then written with a single
// write(2) on an O_APPEND file descriptor. The kernel copies a write page by page and gives up at a
// fatal signal, so kill -9 can cut the last record short; it can never damage an earlier one. A
// reopened log starts on a fresh line, so a torn tail from a crash stays one skipped line.
// Thread-safe.
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace ldv::log {

class SessionLog {
 public:
  SessionLog() = default;
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  // Opens (appending) or creates the file. Returns an error message, empty on success.
  std::string open(const std::filesystem::path& path);
  bool is_open() const;
  void close();

  // Appends {"t": device_time_s, "level": level, "event": event, ...fields}. Returns false if the
  // record could not be written (disk full, closed); the log never throws.
  bool write(double device_time_s, const std::string& level, const std::string& event,
             const nlohmann::json& fields = nlohmann::json::object());
  // Forces the data to the storage device (fsync); called at session milestones, not per record.
  void sync();

  const std::filesystem::path& path() const { return path_; }
  std::size_t records_written() const;

 private:
  void terminate_torn_tail();

  mutable std::mutex mutex_;
  int fd_ = -1;
  std::filesystem::path path_;
  std::size_t records_ = 0;
};

// Reads a JSON-lines file, skipping (and counting) lines that do not parse. A last line without its
// newline is the record a crash cut short: it is reported as torn_tail, not as a bad line.
// For tests and tools.
struct JsonLines {
  std::vector<nlohmann::json> records;
  std::size_t bad_lines = 0;
  bool torn_tail = false;
};
JsonLines read_json_lines(const std::filesystem::path& path);
JsonLines parse_json_lines(const std::string& text);

}  // namespace ldv::log
