#include "cli/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>

namespace ldv::cli {
namespace {

std::map<std::string, std::vector<Command>>& registry() {
  static std::map<std::string, std::vector<Command>> r;
  return r;
}

// CLI11's PositiveNumber and Range let "nan" through (every comparison with NaN is false), so
// every floating-point argument of the chosen command is checked here once, whatever its
// validators: NaN and infinities are never a meaningful device time, distance or rate.
std::string first_non_finite(const CLI::App& sub) {
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0 || opt->get_type_name().find("FLOAT") == std::string::npos) continue;
    for (const std::string& text : opt->results()) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end != text.c_str() && !std::isfinite(v))
        return opt->get_name() + ": '" + text + "' is not a finite number";
    }
  }
  return {};
}

}  // namespace

bool register_command(const std::string& program, Command command) {
  registry()[program].push_back(std::move(command));
  return true;
}

int run_main(const std::string& program, const std::string& description, int argc, char** argv) {
  CLI::App app{description};
  app.require_subcommand(1);
  Context ctx;
  app.add_flag("--json", ctx.json, "Machine-readable JSON on stdout");
  std::vector<std::pair<CLI::App*, Runner>> runners;
  auto& cmds = registry()[program];
  std::sort(cmds.begin(), cmds.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  for (const auto& cmd : cmds) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    sub->add_flag("--json", ctx.json, "Machine-readable JSON on stdout");
    runners.emplace_back(sub, cmd.setup(*sub));
  }
  const auto known = [&](const char* name) {
    return std::any_of(cmds.begin(), cmds.end(), [&](const Command& c) { return c.name == name; });
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::string names;
    for (const auto& cmd : cmds) names += (names.empty() ? "" : ", ") + cmd.name;
    std::fprintf(stderr,
                 "%s: unknown command '%s' (one of: %s)\nRun with --help for more information.\n",
                 program.c_str(), argv[1], names.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the offending flag; --help is a "parse error" with code 0.
    return app.exit(e) == 0 ? 0 : 2;
  }
  for (auto& [sub, run] : runners) {
    if (sub->parsed()) {
      if (const std::string bad = first_non_finite(*sub); !bad.empty()) {
        std::fprintf(stderr, "%s %s: %s\nRun with --help for more information.\n", program.c_str(),
                     sub->get_name().c_str(), bad.c_str());
        return 2;
      }
      try {
        return run(ctx);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s %s: error: %s\n", program.c_str(), sub->get_name().c_str(),
                     e.what());
        return 1;
      }
    }
  }
  return 2;
}

int BenchReport::print(const Context& ctx) const {
  if (ctx.json) {
    nlohmann::json j = details.is_object() ? details : nlohmann::json::object();
    j["bench"] = bench;
    j["metrics"] = metrics;
    j["targets"] = targets;
    std::cout << j.dump(2) << std::endl;
    return 0;
  }
  std::cout << text;
  if (!text.empty() && text.back() != '\n') std::cout << '\n';
  std::cout << "\nmetric                                   value        target\n";
  for (auto it = metrics.begin(); it != metrics.end(); ++it) {
    std::ostringstream line;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", it.value().get<double>());
    line << it.key();
    std::string s = line.str();
    s.resize(std::max<std::size_t>(s.size(), 40), ' ');
    std::string v = buf;
    v.resize(std::max<std::size_t>(v.size(), 12), ' ');
    std::string t = targets.contains(it.key()) ? targets[it.key()].get<std::string>() : "";
    std::cout << s << ' ' << v << ' ' << t << '\n';
  }
  return 0;
}

}  // namespace ldv::cli
