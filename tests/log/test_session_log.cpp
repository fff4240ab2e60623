#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "ldv/log/session_log.h"

namespace ldv::log {
namespace {

std::filesystem::path temp_file(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("ldv_log_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto p = dir / name;
  std::filesystem::remove(p);
  return p;
}

TEST(SessionLog, WritesOneParseableObjectPerLine) {
  const auto path = temp_file("basic.jsonl");
  SessionLog log;
  ASSERT_EQ(log.open(path), "");
  EXPECT_TRUE(log.write(1.5, "info", "focus", {{"step", 2838}, {"level", 512}}));
  EXPECT_TRUE(log.write(2.0, "warn", "bad \xff utf8"));
  log.close();
  EXPECT_FALSE(log.write(3.0, "info", "after close"));
  const JsonLines lines = read_json_lines(path);
  ASSERT_EQ(lines.records.size(), 2u);
  EXPECT_EQ(lines.bad_lines, 0u);
  EXPECT_EQ(lines.records[0]["step"], 2838);
  EXPECT_DOUBLE_EQ(lines.records[0]["t"].get<double>(), 1.5);
  EXPECT_EQ(lines.records[1]["level"], "warn");
}

TEST(SessionLog, OpenReportsWhereItFailed) {
  SessionLog log;
  const std::string err = log.open("/nonexistent-dir/x/session.jsonl");
  EXPECT_NE(err.find("/nonexistent-dir/x/session.jsonl"), std::string::npos) << err;
  EXPECT_FALSE(log.is_open());
}

// A child process logs as fast as it can and is killed with SIGKILL at a random moment; every
// complete line must parse, only the last may be cut short, and the records must be the prefix
// 0..n-1.
TEST(SessionLog, SurvivesKill9AtAnyMoment) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> delay_us(1000, 40000);
  for (int round = 0; round < 8; ++round) {
    const auto path = temp_file("kill" + std::to_string(round) + ".jsonl");
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(ready[0]);
      SessionLog log;
      if (!log.open(path).empty()) ::_exit(3);
      for (long i = 0;; ++i) {
        log.write(0.001 * double(i), "info", "tick", {{"i", i}, {"pad", std::string(200, 'x')}});
        if (i == 0 && ::write(ready[1], "r", 1) != 1) ::_exit(4);  // the kill comes after this
      }
    }
    ::close(ready[1]);
    char c = 0;
    ASSERT_EQ(::read(ready[0], &c, 1), 1) << "child did not start logging";
    ::close(ready[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const JsonLines lines = read_json_lines(path);
    EXPECT_EQ(lines.bad_lines, 0u) << "round " << round;
    EXPECT_GT(lines.records.size(), 0u) << "round " << round;
    for (std::size_t i = 0; i < lines.records.size(); ++i) {
      ASSERT_EQ(lines.records[i]["i"].get<long>(), long(i)) << "round " << round;
    }
  }
}

TEST(SessionLog, ReopenAfterATornTailStartsAFreshLine) {
  const auto path = temp_file("torn.jsonl");
  {
    std::ofstream out(path, std::ios::binary);
    out << "{\"i\":0}\n{\"i\":1,\"pa";
  }
  JsonLines lines = read_json_lines(path);
  EXPECT_TRUE(lines.torn_tail);
  EXPECT_EQ(lines.bad_lines, 0u);
  ASSERT_EQ(lines.records.size(), 1u);

  SessionLog log;
  ASSERT_EQ(log.open(path), "");
  EXPECT_TRUE(log.write(2.0, "info", "resumed", {{"i", 2}}));
  log.close();
  lines = read_json_lines(path);
  EXPECT_FALSE(lines.torn_tail);
  EXPECT_EQ(lines.bad_lines, 1u);  // the cut record, now on a line of its own
  ASSERT_EQ(lines.records.size(), 2u);
  EXPECT_EQ(lines.records[1]["i"], 2);
}

}  // namespace
}  // namespace ldv::log
