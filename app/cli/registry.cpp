#include "cli/registry.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

namespace ldv::cli {
namespace {

std::map<std::string, std::vector<Command>>& registry() {
  static std::map<std::string, std::vector<Command>> r;
  return r;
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (auto& [sub, run] : runners) {
    if (sub->parsed()) {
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
