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

// One rung of the fidelity ladder (docs/reports.md, "Fidelity ladder"): the same design point,
// views and crop through ANN float → reference SNN (float) → golden (fixed point) → systemc →
// rtl. Quality and energy per rung, and each simulator's speed against its cycle and energy
// error relative to rtl (null on the rtl row itself and when rtl was not run for that point).
struct LadderRow {
  std::string point, level;  // level: ann, reference, analytic, golden, systemc, rtl
  double speed = 0;          // simulated samples per second of wall time
  nlohmann::json psnr_db, psnr_vs_ann_db;  // against ground truth, against the ANN's render
  nlohmann::json energy_paper_j;           // Eq. 22 MACs × 3.2 pJ (ann) or Eq. 23 ACs × 0.1 pJ (SNN)
  nlohmann::json cycles, energy_j, cycle_err, energy_err;  // energy_j: arch model (ann: the ANN accelerator's)
  nlohmann::json bit_exact_vs_golden;
  nlohmann::json to_json() const;
};
// A ladder exists for every design point that at least two of golden, systemc and rtl ran;
// the ann and reference records on the same scene, views and crop (and T, T_temp, coding for
// reference) join it as the first rungs.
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
