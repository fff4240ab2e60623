// ldv-bench fuzz: runs every libFuzzer target (built by scripts/fuzz into build-fuzz/bin) for a
// number of executions and reports how many ran and whether any crashed (issue #10).
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <sstream>
#include <string>

#include "cli/registry.h"

namespace {

struct Options {
  std::string fuzz_bin_dir = std::string(LDV_SOURCE_DIR) + "/build-fuzz/bin";
  long runs = 1000000;
  int max_seconds = 1800;
};

struct RunResult {
  long executions = 0;
  bool crashed = false;
  std::string tail;
};

RunResult run_fuzzer(const std::filesystem::path& bin, const Options& o) {
  const auto corpus = bin.parent_path().parent_path() / "corpus" / bin.filename();
  std::filesystem::create_directories(corpus);
  const std::string cmd =
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 '" + bin.string() +
      "' -runs=" + std::to_string(o.runs) + " -max_total_time=" + std::to_string(o.max_seconds) +
      " -max_len=8192 -timeout=10 -rss_limit_mb=2048 -artifact_prefix='" +
      (bin.parent_path().parent_path() / ("crash-" + bin.filename().string() + "-")).string() +
      "' '" + corpus.string() + "' 2>&1";
  RunResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) {
    r.crashed = true;
    r.tail = "cannot start " + bin.string();
    return r;
  }
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) {
    out += buf;
    if (out.size() > 200000) out.erase(0, out.size() - 100000);
  }
  const int status = ::pclose(pipe);
  r.crashed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::regex done(R"(Done (\d+) runs)");
  std::smatch m;
  std::string::const_iterator from = out.cbegin();
  while (std::regex_search(from, out.cend(), m, done)) {
    r.executions = std::stol(m[1]);
    from = m.suffix().first;
  }
  r.tail = out.size() > 2000 ? out.substr(out.size() - 2000) : out;
  return r;
}

LDV_REGISTER_COMMAND(
    bench, "fuzz", "Run every libFuzzer target (build them with scripts/fuzz first)",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--fuzz-bin-dir", o->fuzz_bin_dir, "Folder holding the fuzz_* executables");
      sub.add_option("--runs", o->runs, "Executions per target")->check(CLI::PositiveNumber);
      sub.add_option("--max-seconds", o->max_seconds, "Time bound per target")
          ->check(CLI::PositiveNumber);
      return [o](const ldv::cli::Context& ctx) {
        namespace fs = std::filesystem;
        if (!fs::is_directory(o->fuzz_bin_dir)) {
          throw std::runtime_error("no fuzz targets in '" + o->fuzz_bin_dir +
                                   "': run scripts/fuzz first");
        }
        ldv::cli::BenchReport r;
        r.bench = "fuzz";
        std::ostringstream text;
        long min_exec = -1;
        int crashes = 0, targets = 0;
        nlohmann::json per_target = nlohmann::json::object();
        for (const auto& entry : fs::directory_iterator(o->fuzz_bin_dir)) {
          const std::string name = entry.path().filename().string();
          if (name.rfind("fuzz_", 0) != 0 || !entry.is_regular_file()) continue;
          const RunResult res = run_fuzzer(entry.path(), *o);
          ++targets;
          crashes += res.crashed ? 1 : 0;
          min_exec = min_exec < 0 ? res.executions : std::min(min_exec, res.executions);
          per_target[name] = {{"executions", res.executions}, {"crashed", res.crashed}};
          text << name << ": " << res.executions << " executions"
               << (res.crashed ? "  CRASHED\n" : "\n");
          if (res.crashed) text << res.tail << "\n";
        }
        r.details["per_target"] = per_target;
        r.metric("targets", targets);
        r.metric("min_executions_per_target", double(std::max<long>(min_exec, 0)));
        r.metric("crashes", crashes);
        r.target("min_executions_per_target", ">= 1000000");
        r.target("crashes", "== 0");
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
