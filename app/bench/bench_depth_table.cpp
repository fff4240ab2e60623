// ldv-bench depth-table: the paper's Table 1 (depth error of the camera/laser triangulation) from
// the model of eqs. 9-10, with every input overridable.
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "cli/registry.h"
#include "ldv/geometry/depth_error.h"
#include "ldv/geometry/rotation.h"

namespace {

struct Options {
  double pixel_error_px = 1.0;
  double focal_px = 27450.0;
  double ptu_resolution_deg = 0.013;
  double baseline_m = 1.0;
  std::vector<double> depths_m{5, 10, 30, 50, 100, 200};
};

// Table 1 as printed in the paper (absolute m, relative %); the 50 m relative entry is a misprint.
constexpr double kPrintedAbs[] = {0.01, 0.03, 0.24, 0.65, 2.62, 10.46};
constexpr double kPrintedRel[] = {0.13, 0.26, 0.78, 1.21, 2.62, 5.23};
constexpr double kPrintedDepth[] = {5, 10, 30, 50, 100, 200};

LDV_REGISTER_COMMAND(
    bench, "depth-table", "Table 1: depth error vs depth from eqs. 9-10",
    [](CLI::App& sub) -> ldv::cli::Runner {
      auto o = std::make_shared<Options>();
      sub.add_option("--pixel-error-px", o->pixel_error_px, "Spot localisation error dx")
          ->check(CLI::PositiveNumber);
      sub.add_option("--focal-px", o->focal_px, "Focal length f in pixels")
          ->check(CLI::PositiveNumber);
      sub.add_option("--ptu-resolution-deg", o->ptu_resolution_deg, "PTU angular resolution")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--baseline-m", o->baseline_m, "Baseline B between O_C and O'_L")
          ->check(CLI::PositiveNumber);
      sub.add_option("--depths-m", o->depths_m, "Depths to tabulate")->check(CLI::PositiveNumber);
      return [o](const ldv::cli::Context& ctx) {
        ldv::geom::DepthErrorModel m;
        m.pixel_error_px = o->pixel_error_px;
        m.focal_px = o->focal_px;
        m.ptu_resolution_rad = ldv::geom::deg_to_rad(o->ptu_resolution_deg);
        m.baseline_m = o->baseline_m;
        ldv::cli::BenchReport r;
        r.bench = "depth-table";
        nlohmann::json rows = nlohmann::json::array();
        std::ostringstream text;
        text << "Table 1: depth error, dD = D^2 (dx/f + dPTU) / B  (dx=" << m.pixel_error_px
             << " px, f=" << m.focal_px << " px, dPTU=" << o->ptu_resolution_deg
             << " deg, B=" << m.baseline_m << " m)\n\n";
        text << "Depth (m)            ";
        for (double d : o->depths_m) {
          char b[32];
          std::snprintf(b, sizeof b, "%9g", d);
          text << b;
        }
        text << "\nAbsolute error (m)   ";
        double max_dev_pct = 0.0;
        for (double d : o->depths_m) {
          char b[32];
          std::snprintf(b, sizeof b, "%9.3f", m.absolute_error_m(d));
          text << b;
        }
        text << "\nRelative error (%)   ";
        for (double d : o->depths_m) {
          char b[32];
          std::snprintf(b, sizeof b, "%9.2f", 100.0 * m.relative_error(d));
          text << b;
          nlohmann::json row{{"depth_m", d},
                             {"abs_error_m", m.absolute_error_m(d)},
                             {"rel_error_pct", 100.0 * m.relative_error(d)}};
          for (int i = 0; i < 6; ++i) {
            if (kPrintedDepth[i] == d) {
              row["paper_abs_error_m"] = kPrintedAbs[i];
              row["paper_rel_error_pct"] = kPrintedRel[i];
              if (d >= 30)
                max_dev_pct = std::max(
                    max_dev_pct, 100.0 * std::abs(m.absolute_error_m(d) / kPrintedAbs[i] - 1.0));
            }
          }
          rows.push_back(row);
        }
        text << "\n\nPaper (printed)      ";
        for (double a : kPrintedAbs) {
          char b[32];
          std::snprintf(b, sizeof b, "%9.2f", a);
          text << b;
        }
        text << "\n(The paper prints 1.21 % at 50 m; its own 0.65 m gives 1.30 %.)\n";
        r.details["rows"] = rows;
        r.details["inputs"] = {{"pixel_error_px", m.pixel_error_px},
                               {"focal_px", m.focal_px},
                               {"ptu_resolution_deg", o->ptu_resolution_deg},
                               {"baseline_m", m.baseline_m}};
        r.metric("angular_error_urad", 1e6 * m.angular_error_rad());
        r.metric("max_abs_error_deviation_pct_vs_table1_30_200m", max_dev_pct);
        r.text = text.str();
        return r.print(ctx);
      };
    });

}  // namespace
