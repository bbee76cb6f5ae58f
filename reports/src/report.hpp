#pragma once
// `spikenerf report --in DIR --out DIR`: the sweep's results.jsonl (and any render report
// *.json in DIR) become report.md, report.html with the same content, and PNG plots drawn by
// reports/plot.py (python3-matplotlib). Tables: every point, the Pareto frontier of PSNR
// against energy, the paper comparison, scene-adaptive savings, and the fidelity ladder.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace spikenerf::reports {

// Reads DIR/results.jsonl (one record per line) and DIR/*.json render reports.
std::vector<nlohmann::json> load_records(const std::string& dir);

// One row of the fidelity ladder: a simulator level of one design point, its speed and its
// error against rtl (null when rtl was not run for that point).
struct LadderRow {
  std::string point, level;  // level: analytic, golden, systemc, rtl
  double speed = 0;          // simulated samples per second of wall time
  nlohmann::json cycles, energy_j, cycle_err, energy_err;
};
std::vector<LadderRow> fidelity_ladder(const std::vector<nlohmann::json>& records);

// Indices of the records on the Pareto frontier of (max psnr_db, min energy at `key`).
std::vector<size_t> pareto_front(const std::vector<nlohmann::json>& records, const std::string& key);

struct ReportOutput {
  std::string markdown, html;
  std::vector<std::string> plots;  // files written
};
// Builds the report; `plot_script` empty skips the plots (the tables are still written).
ReportOutput build_report(const std::string& in_dir, const std::string& out_dir, const std::string& plot_script,
                          const std::string& python = "python3");

}  // namespace spikenerf::reports
