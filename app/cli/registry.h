#pragma once
// Self-registering sub-commands for ldv-bench and ldv-engine. A file adds one with
//   LDV_REGISTER_COMMAND(bench, "spot", "Table 3 experiment ...", [](CLI::App& sub) {
//     auto opts = std::make_shared<Options>();  sub.add_option("--seed", opts->seed);
//     return [opts](const ldv::cli::Context& ctx) -> int { ... };
//   });
// The setup function declares the sub-command's flags; the returned runner executes it.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ldv::cli {

struct Context {
  bool json = false;  // --json: machine-readable output on stdout
};

using Runner = std::function<int(const Context&)>;
using Setup = std::function<Runner(CLI::App& sub)>;

struct Command {
  std::string name;
  std::string description;
  Setup setup;
};

// `program` is "bench" or "engine".
bool register_command(const std::string& program, Command command);

// Parses argv for `program`, runs the chosen sub-command and returns the exit code. Errors in the
// arguments print the offending flag and exit 2.
int run_main(const std::string& program, const std::string& description, int argc, char** argv);

// The benchmark report convention of DEVELOPERS.md:
//   {"bench": NAME, "metrics": {name: number}, "targets": {name: "<= 0.3"}, ...details}
struct BenchReport {
  std::string bench;
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json targets = nlohmann::json::object();
  nlohmann::json details = nlohmann::json::object();
  std::string text;  // human-readable body printed without --json

  void metric(const std::string& name, double value) { metrics[name] = value; }
  void target(const std::string& name, const std::string& rule) { targets[name] = rule; }
  // Prints JSON or text (text ends with a metrics/targets table). Returns 0.
  int print(const Context& ctx) const;
};

}  // namespace ldv::cli

#define LDV_CLI_CONCAT_INNER(a, b) a##b
#define LDV_CLI_CONCAT(a, b) LDV_CLI_CONCAT_INNER(a, b)
#define LDV_REGISTER_COMMAND(program, name, description, ...)       \
  static const bool LDV_CLI_CONCAT(ldv_cli_registered_, __LINE__) = \
      ::ldv::cli::register_command(#program, ::ldv::cli::Command{name, description, __VA_ARGS__})
