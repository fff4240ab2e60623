// ldv-engine devices probe --devices FILE: connects to every device of a device configuration on
// its own and reports what answered, over which link, with what parameters, and how the line
// behaved (retries, timeouts, resynchronisations).
#if __has_include("ldv/drivers/make_devices.h")
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/registry.h"
#include "ldv/drivers/make_devices.h"

namespace {

struct Options {
  std::string devices_file;
  std::string scene;  // overrides the file's scene
};

nlohmann::json link_json(const ldv::drivers::LinkStats& s) {
  return {{"requests", s.requests},
          {"timeouts", s.timeouts},
          {"protocol_errors", s.protocol_errors},
          {"device_errors", s.device_errors},
          {"resyncs", s.resyncs},
          {"reconnects", s.reconnects},
          {"retries", s.retries},
          {"recovered", s.recovered},
          {"failed", s.failed}};
}

int probe(const Options& o, const ldv::cli::Context& ctx) {
  auto config = ldv::drivers::load_device_config(o.devices_file);
  if (!config) {
    std::fprintf(stderr, "ldv-engine devices probe: %s\n", config.status().to_string().c_str());
    return 1;
  }
  if (!o.scene.empty()) config->scene = o.scene;
  const auto reports = ldv::drivers::probe_devices(*config);
  int failures = 0;
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : reports) {
    if (!r.ok) ++failures;
    nlohmann::json facts = nlohmann::json::object();
    for (const auto& [k, v] : r.facts) facts[k] = v;
    out.push_back({{"device", r.device},
                   {"mode", r.mode},
                   {"endpoint", r.endpoint},
                   {"ok", r.ok},
                   {"status", r.status},
                   {"connect_s", r.connect_s},
                   {"facts", facts},
                   {"link", link_json(r.link)}});
  }
  if (ctx.json) {
    std::printf("%s\n",
                nlohmann::json{{"devices_file", o.devices_file}, {"devices", out}}.dump(2).c_str());
  } else {
    std::printf("devices probe: %s\n", o.devices_file.c_str());
    for (const auto& r : reports) {
      std::printf("\n%-8s %-8s %s  (%s, %.3f s)\n", r.device.c_str(), r.mode.c_str(),
                  r.ok ? "answers" : "NO ANSWER", r.endpoint.empty() ? "-" : r.endpoint.c_str(),
                  r.connect_s);
      if (!r.ok) std::printf("    %s\n", r.status.c_str());
      for (const auto& [k, v] : r.facts) std::printf("    %-28s %s\n", k.c_str(), v.c_str());
      if (r.link.requests > 0)
        std::printf("    %-28s %s\n", "link", ldv::drivers::to_string(r.link).c_str());
    }
  }
  return failures == 0 ? 0 : 1;
}

LDV_REGISTER_COMMAND(engine, "devices", "Device configuration tools (probe: what answers and how)",
                     [](CLI::App& sub) -> ldv::cli::Runner {
                       auto o = std::make_shared<Options>();
                       sub.require_subcommand(1);
                       CLI::App* p = sub.add_subcommand(
                           "probe", "Connect to each configured device and report");
                       p->add_option("--devices", o->devices_file, "Device configuration (JSON)")
                           ->required()
                           ->check(CLI::ExistingFile);
                       p->add_option("--scene", o->scene,
                                     "Scene for sim/emulated devices (overrides the file)");
                       return [o, p](const ldv::cli::Context& ctx) {
                         if (p->parsed()) return probe(*o, ctx);
                         return 2;
                       };
                     });

}  // namespace
#endif
