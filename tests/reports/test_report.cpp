// The report's tables from render records: the fidelity ladder joins the float rungs (ann,
// reference) to the hardware point and measures errors against rtl; the Pareto front keeps
// only points no other point beats on both PSNR and energy.
#include "reports/src/report.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

using namespace spikenerf;
using namespace spikenerf::reports;
using nlohmann::json;

namespace {

json rec(const std::string& backend, double psnr, double paper_j) {
  json r{{"schema", "spikenerf.render.v1"}, {"scene", "s"}, {"views", {0}}, {"crop", {1, 2, 4, 4}}, {"backend", backend},
         {"psnr_db", psnr}, {"sim_samples_per_s", 100.0}};
  if (backend == "ann") {
    r["energy_j"] = {{"ann_paper", paper_j}};
    return r;
  }
  r["T"] = 64;
  r["t_temp"] = 16;
  r["coding"] = "poisson";
  r["psnr_vs_ann_db"] = psnr + 10;
  r["energy_j"] = {{"snn_paper", paper_j}, {"ann_paper", 2.0}};
  if (backend != "reference") r["point"] = {{"weight_bits", 16}, {"vmem_bits", 32}, {"arch", "default"}};
  return r;
}

}  // namespace

TEST(Ladder, JoinsFloatRungsAndMeasuresAgainstRtl) {
  std::vector<json> rs = {rec("ann", 30, 2.0), rec("reference", 29.5, 1.1), rec("golden", 29.4, 1.0),
                          rec("systemc", 29.4, 1.0), rec("rtl", 29.4, 1.0)};
  rs[3]["cycles"] = 990;
  rs[3]["energy_j"]["snn_arch"] = {{"total", 0.9}};
  rs[3]["energy_j"]["ann_arch"] = {{"total", 5.0}};
  rs[4]["cycles"] = 1000;
  rs[4]["energy_j"]["snn_arch"] = {{"total", 1.0}};
  rs[4]["energy_j"]["ann_arch"] = {{"total", 5.0}};
  rs[4]["bit_exact_vs_golden"] = true;
  // Another crop's reference must not join this ladder.
  json other = rec("reference", 10, 9.0);
  other["crop"] = {0, 0, 4, 4};
  rs.push_back(other);
  const auto rows = fidelity_ladder(rs);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].level, "ann");
  EXPECT_EQ(rows[0].energy_paper_j.get<double>(), 2.0);
  EXPECT_EQ(rows[0].energy_j.get<double>(), 5.0);  // the ANN accelerator, from the rtl record
  EXPECT_TRUE(rows[0].psnr_vs_ann_db.is_null());
  EXPECT_EQ(rows[1].level, "reference");
  EXPECT_DOUBLE_EQ(rows[1].psnr_db.get<double>(), 29.5);
  EXPECT_DOUBLE_EQ(rows[1].energy_paper_j.get<double>(), 1.1);
  EXPECT_EQ(rows[2].level, "golden");
  EXPECT_TRUE(rows[2].cycles.is_null());
  EXPECT_EQ(rows[3].level, "systemc");
  EXPECT_NEAR(rows[3].cycle_err.get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(rows[3].energy_err.get<double>(), 0.1, 1e-12);
  EXPECT_EQ(rows[4].level, "rtl");
  EXPECT_DOUBLE_EQ(rows[4].cycles.get<double>(), 1000);
  // rtl is what the errors are measured against: its own row has none (a 0 would be by construction).
  EXPECT_TRUE(rows[4].cycle_err.is_null());
  EXPECT_TRUE(rows[4].energy_err.is_null());
  EXPECT_TRUE(rows[4].bit_exact_vs_golden.get<bool>());
}

TEST(Ladder, OneSimulatorAloneIsNoLadder) {
  EXPECT_TRUE(fidelity_ladder({rec("ann", 30, 2), rec("reference", 29, 1), rec("golden", 29, 1)}).empty());
}

TEST(Pareto, KeepsOnlyUndominatedSnnPoints) {
  // (energy, PSNR): (1, 20) (2, 25) (3, 24: dominated by (2, 25)) (4, 26); the ann record never counts.
  std::vector<json> rs = {rec("golden", 20, 1), rec("golden", 25, 2), rec("golden", 24, 3), rec("golden", 26, 4),
                          rec("ann", 40, 0.5)};
  const auto f = pareto_front(rs, "energy_j.snn_paper");
  EXPECT_EQ(f, (std::vector<size_t>{0, 1, 3}));
}

TEST(SweepSpec, EtsAndPacketRays) {
  const char* y = "scenes: [{name: a, data: d, ann: m}]\nets: tau\npacket_rays: 8\n";
  const SweepSpec s = parse_sweep_spec(y, "x.yaml", "");
  EXPECT_EQ(s.ets, "tau");
  EXPECT_EQ(s.packet_rays, 8);
  EXPECT_EQ(parse_sweep_spec("scenes: [{name: a, data: d, ann: m}]\n", "x.yaml", "").ets, "epsilon");
  EXPECT_THROW(parse_sweep_spec("scenes: [{name: a, data: d, ann: m}]\nets: always\n", "x.yaml", ""), Error);
}

// The per-frame energy table (issue 14): energies of the rendered rays scaled to the frame,
// nJ per evaluated sample, fps from the measured cycles; golden takes the dataflow model's
// event energy (its counters have no cycles, so no leakage).
TEST(Report, ArchPerFrameTable) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("spikenerf_report_energy_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "in");
  json sc = rec("systemc", 30, 1.0);
  sc["rays"] = 16;
  sc["width"] = 100;
  sc["height"] = 100;
  sc["samples"] = {{"evaluated", 1000}};
  sc["cycles"] = 500;
  sc["latency_s"] = {{"total", 2e-3}};
  sc["energy_j"]["snn_arch"] = {{"total", 2e-3}, {"per_component", {{"weight_sram", 1.5e-3}, {"leakage", 0.5e-3}}}};
  sc["energy_j"]["ann_arch"] = {{"total", 1e-4}, {"latency_s", 1e-4}, {"cycles", 50}, {"per_component", {{"mac_array", 1e-4}}}};
  json g = sc;
  g["backend"] = "golden";
  g["cycles"] = 0;
  g["latency_s"] = {{"total", 0.0}};
  g["dataflow_model"] = {{"clock_hz", 5e5}, {"event", {{"total", 4e-3}, {"cycles", 1000}}}};
  write_file_atomic((dir / "in" / "sc.json").string(), sc.dump());
  write_file_atomic((dir / "in" / "g.json").string(), g.dump());
  const ReportOutput r = build_report((dir / "in").string(), (dir / "out").string(), "");
  // 10000 pixels / 16 rays = 625: 2 mJ -> 1250 mJ per frame; 2e-3 J / 1000 samples = 2000 nJ;
  // fps = 1 / (2 ms · 625) = 0.8; the ANN 62.5 mJ per frame; ratio 0.05.
  EXPECT_NE(r.markdown.find("| 1250.000 | 62.500 | 0.0500 | 2000.0 | 100.0 |"), std::string::npos) << r.markdown;
  EXPECT_NE(r.markdown.find("| 0.8 |"), std::string::npos);
  // golden: 4 mJ of the model -> 2500 mJ per frame, 1000 cycles at 0.5 MHz = 2 ms -> 0.8 fps.
  EXPECT_NE(r.markdown.find("(event: model) | 100×100 | 30.000 | – | 2500.000 | 62.500 | 0.0250 | 4000.0 |"),
            std::string::npos);
  EXPECT_NE(r.markdown.find("weight_sram 937.500 (75%)"), std::string::npos);
  std::filesystem::remove_all(dir);
}
