// ldv-engine / ldv-bench refuse bad input with a clear message naming the place and a non-zero
// exit, without crashing; and `ldv-engine mission --scene assets/scenes/corridor.json ...` runs
// from the repository root (ctest runs these tests there).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CmdResult {
  int exit_code = -1;  // the program's exit code (the shell reports a signal as 128 + n)
  std::string output;  // stdout and stderr together
};

CmdResult run_cmd(const std::string& command) {
  CmdResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;)
    r.output.append(buf.data(), n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  return r;
}

std::string engine() {
  return LDV_ENGINE_EXE;
}
std::string bench() {
  return LDV_BENCH_EXE;
}

// A scratch folder per test.
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("ldv_cli_" + name + "_" + std::to_string(static_cast<long>(getpid())));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path f = dir / name;
  std::ofstream(f) << text;
  return f;
}

// A refusal: a non-zero exit that is not a signal (2 for argument errors), and the output names
// `place`.
void expect_refused(const std::string& command, const std::string& place) {
  const CmdResult r = run_cmd(command);
  EXPECT_TRUE(r.exit_code > 0 && r.exit_code < 128) << command << "\nexit " << r.exit_code << "\n"
                                                    << r.output;
  EXPECT_NE(r.output.find(place), std::string::npos)
      << command << "\nexpected the message to name '" << place << "':\n"
      << r.output;
}

TEST(CliBadInput, UnknownSubcommandAndFlag) {
  expect_refused(engine() + " no-such-command", "'no-such-command'");
  expect_refused(engine() + " mission --out /tmp/x --no-such-flag", "--no-such-flag");
  expect_refused(bench() + " no-such-bench", "'no-such-bench'");
  expect_refused(bench() + " safety --missions 0", "--missions");
}

TEST(CliBadInput, OutOfRangeAndNotANumber) {
  const fs::path d = scratch("range");
  expect_refused(engine() + " mission --duration -5 --out " + d.string(), "--duration");
  expect_refused(engine() + " mission --duration inf --out " + d.string(), "--duration");
  expect_refused(engine() + " mission --duration abc --out " + d.string(), "--duration");
  expect_refused(engine() + " mission --candidates 99 --out " + d.string(), "--candidates");
  expect_refused(engine() + " mission --focus warp --out " + d.string(), "--focus");
  expect_refused(engine() + " mission --duration 5", "--out");  // required
  expect_refused(engine() + " mission --duration nan --out " + d.string(), "--duration");
  expect_refused(engine() + " render --scene corridor --pan nan --out " + (d / "x.png").string(),
                 "--pan");
  expect_refused(engine() + " render --scene corridor --zoom 99999 --out " + (d / "x.png").string(),
                 "--zoom");
  expect_refused(bench() + " faults --per-minute nan", "--per-minute");
  expect_refused(bench() + " safety --duration nan", "--duration");
  fs::remove_all(d);
}

TEST(CliBadInput, MissingAndMalformedSceneFiles) {
  const fs::path d = scratch("scene");
  const fs::path out = d / "out";
  expect_refused(engine() + " mission --scene " + (d / "missing.json").string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "missing.json");
  const fs::path truncated = write(d, "truncated.json", "{\"name\": \"x\", \"surfaces\": [");
  expect_refused(engine() + " mission --scene " + truncated.string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "truncated.json");
  // A number where the field needs one, given as text; and a huge number.
  std::ifstream in("assets/scenes/corridor.json");
  ASSERT_TRUE(in) << "run from the repository root";
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string bad = text;
  const auto at = bad.find("\"height_m\": 1.75");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 16, "\"height_m\": \"tall\"");
  const fs::path typed = write(d, "typed.json", bad);
  expect_refused(engine() + " mission --scene " + typed.string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "height_m");
  std::string huge = text;
  huge.replace(huge.find("\"height_m\": 1.75"), 16, "\"height_m\": 1e999");
  const fs::path big = write(d, "huge.json", huge);
  expect_refused(engine() + " render --scene " + big.string() + " --out " + (d / "x.png").string(),
                 "huge.json");
  expect_refused(
      engine() + " render --scene " + truncated.string() + " --out " + (d / "x.png").string(),
      "truncated.json");
  fs::remove_all(d);
}

TEST(CliBadInput, MissingAndMalformedCalibrationFiles) {
  const fs::path d = scratch("calib");
  const fs::path out = d / "out";
  expect_refused(engine() + " mission --calibration " + (d / "nope.yaml").string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "nope.yaml");
  const fs::path bad = write(d, "bad.yaml", "%YAML:1.0\n---\nrig: [1, 2\n");
  expect_refused(engine() + " mission --calibration " + bad.string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "bad.yaml");
  const fs::path empty = write(d, "empty.yaml", "");
  expect_refused(engine() + " mission --calibration " + empty.string() +
                     " --duration 5 --no-audio --out " + out.string(),
                 "empty.yaml");
  fs::remove_all(d);
}

TEST(CliBadInput, MissingAndMalformedDeviceFiles) {
  const fs::path d = scratch("devices");
  expect_refused(engine() + " devices probe --devices " + (d / "none.json").string(), "none.json");
  const fs::path bad = write(d, "bad.json", "{\"camera\": {\"mode\": ");
  expect_refused(engine() + " devices probe --devices " + bad.string(), "bad.json");
  const fs::path wrong = write(d, "wrong.json", "{\"camera\": {\"mode\": \"teleport\"}}");
  expect_refused(engine() + " devices probe --devices " + wrong.string(), "teleport");
  expect_refused(bench() + " drivers --devices " + bad.string(), "bad.json");
  fs::remove_all(d);
}

TEST(CliSmoke, ShortMissionFromTheRepositoryRoot) {
  const fs::path d = scratch("smoke");
  const CmdResult r = run_cmd(
      engine() + " mission --scene assets/scenes/corridor.json --duration 5 --no-audio --out " +
      d.string());
  // Five seconds may end before anyone is detected (exit 2, a reported mission status); what
  // must hold is a normal exit and the reports written.
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << "exit " << r.exit_code << "\n" << r.output;
  EXPECT_TRUE(fs::exists(d / "report.json")) << r.output;
  EXPECT_TRUE(fs::exists(d / "report.md")) << r.output;
  fs::remove_all(d);
}

}  // namespace
