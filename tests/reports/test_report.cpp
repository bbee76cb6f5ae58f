// The report's tables from render records: the fidelity ladder joins the float rungs (ann,
// reference) to the hardware point and measures errors against rtl; the Pareto front keeps
// only points no other point beats on both PSNR and energy.
#include "reports/src/report.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>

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
