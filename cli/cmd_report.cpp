// `spikenerf report --in DIR --out DIR`: Markdown + HTML + matplotlib plots from a sweep's
// results.jsonl and any render reports in DIR (reports/src/report.hpp).
#include "cli/registry.hpp"
#include "reports/src/report.hpp"
#include "workloads/io/error.hpp"
#include "spikenerf_paths.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <memory>
#include <string>

namespace spikenerf::cli {
namespace {

Registrar reg("report", "build report.md/report.html and PNG plots from a sweep folder", [](CLI::App& sub) {
  auto in = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto script = std::make_shared<std::string>(std::string(SPIKENERF_SOURCE_DIR) + "/reports/plot.py");
  auto python = std::make_shared<std::string>("/usr/bin/python3");
  auto no_plots = std::make_shared<bool>(false);
  sub.add_option("--in", *in, "sweep folder (results.jsonl) or a folder of render reports")->required();
  sub.add_option("--out", *out, "report folder")->required();
  sub.add_option("--plot-script", *script, "the matplotlib script")->capture_default_str();
  sub.add_option("--python", *python, "python3 interpreter")->capture_default_str();
  sub.add_flag("--no-plots", *no_plots, "tables only");
  return [=]() -> int {
    if (!*no_plots && !std::filesystem::exists(*script)) fail("report: plot script {} not found (--plot-script)", *script);
    const auto r = reports::build_report(*in, *out, *no_plots ? "" : *script, *python);
    fmt::print("report: {}/report.md, {}/report.html, {} plots\n", *out, *out, r.plots.size());
    return 0;
  };
});

}  // namespace
}  // namespace spikenerf::cli
