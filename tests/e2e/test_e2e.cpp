// The README's main job end to end (issue 15): `spikenerf demo` as a user runs it, on a tiny
// version of the default scene (32×32 views, the shipped `tiny` model, T = 8) in a scratch folder, checking every output
// the demo promises (cli/cmd_demo.cpp, README "Commands"): the dataset and ground-truth views,
// the SNN and program files, the ann and golden renders of the test views, the systemc and rtl
// crops checked bit for bit against golden with equal cycles, report.json, summary.md and the
// stage logs. The numbers in report.json are checked against the per-backend reports they were
// read from, so a summary that drifts from its sources fails too.
#include "compiler/isa/program_io.hpp"
#include "reports/src/sweep.hpp"
#include "workloads/io/image.hpp"
#include "spikenerf_paths.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace spikenerf;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

json read_json(const fs::path& p) {
  EXPECT_TRUE(fs::is_regular_file(p)) << p;
  return json::parse(slurp(p));
}

// The demo runs once; ctest registers one test (gtest_discover_tests would otherwise run the
// whole job once per TEST).
struct Demo {
  static void run() {
    out_ = fs::temp_directory_path() / fmt::format("spikenerf_e2e_{}", ::getpid());
    fs::remove_all(out_);
    const std::string exe = std::string(SPIKENERF_BINARY_DIR) + "/cli/spikenerf";
    log_ = (fs::temp_directory_path() / fmt::format("spikenerf_e2e_{}.log", ::getpid())).string();
    // The tiny job: 32×32 views (4 per split), the shipped tiny model (trained on spheres at 32),
    // 2 ground-truth views, test view 0 through ann and golden, a 2×2 crop through systemc and
    // rtl, T = 8 with 4 ETS phase-1 steps.
    const std::string model = std::string(SPIKENERF_SOURCE_DIR) + "/workloads/models/tiny.safetensors";
    rc_ = reports::run_process({exe, "demo", "--out", out_.string(), "--model", model, "--res", "32", "--views", "2",
                                "--render-views", "0", "--crop", "14,14,2,2", "--T", "8", "--t-temp", "4", "--threads",
                                "1", "--dataset-views", "4", "--calib-rays", "64"},
                               log_);
  }
  static void clean() {
    fs::remove_all(out_);
    fs::remove(log_);
  }
  static fs::path out_;
  static std::string log_;
  static int rc_;
};
fs::path Demo::out_;
std::string Demo::log_;
int Demo::rc_ = -1;

void exits_zero_with_the_verdict_and_table() {
  const std::string log = slurp(Demo::log_);
  ASSERT_EQ(Demo::rc_, 0) << log;
  EXPECT_NE(log.find("verdict: systemc and rtl are bit-identical to golden"), std::string::npos) << log;
  EXPECT_NE(log.find("| quantity | value |"), std::string::npos) << log;
  const std::string md = slurp(Demo::out_ / "summary.md");
  EXPECT_EQ(md.rfind("# spikenerf demo", 0), 0u) << md;
  EXPECT_NE(md.find("| bit-exact systemc / rtl vs golden | yes / yes |"), std::string::npos) << md;
}

void writes_the_dataset_views_and_pipeline_files() {
  const fs::path& out_ = Demo::out_;
  for (const char* split : {"train", "val", "test"})
    EXPECT_TRUE(fs::is_regular_file(out_ / "scene" / fmt::format("transforms_{}.json", split))) << split;
  for (int k = 0; k < 2; ++k)
    for (const char* ext : {"png", "exr"}) {
      const Image im = read_image((out_ / "views" / fmt::format("gt_test_{:03d}.{}", k, ext)).string());
      EXPECT_EQ(im.width, 32) << k << ext;
      EXPECT_EQ(im.height, 32) << k << ext;
    }
  EXPECT_FALSE(fs::exists(out_ / "views" / "gt_test_002.png"));  // --views 2
  const isa::Program p = isa::load_program((out_ / "spheres.snp").string());
  EXPECT_EQ(p.meta["T"].get<int>(), 8);
  EXPECT_EQ(p.meta["t_temp"].get<int>(), 4);
  EXPECT_TRUE(fs::file_size(out_ / "spheres.snn.safetensors") > 0);
  EXPECT_NE(slurp(out_ / "spheres.s").find("HALT"), std::string::npos);
  for (const char* stage : {"convert", "compile", "render_ann", "render_golden", "render_systemc", "render_rtl",
                            "render_golden_dataflow", "render_golden_dataflow_qcfs"})
    EXPECT_TRUE(fs::is_regular_file(out_ / "logs" / fmt::format("{}.log", stage))) << stage;
  // Full test view 0 through ann and golden, the 2×2 crop through systemc and rtl.
  for (const char* be : {"ann", "golden"}) {
    const Image im = read_image((out_ / be / "test_000.png").string());
    EXPECT_EQ(im.width * im.height, 32 * 32) << be;
  }
  for (const char* be : {"systemc", "rtl"})
    for (const char* f : {"test_000.png", "test_000_golden.png"}) {  // the crop, and golden's on the same samples
      const Image im = read_image((out_ / be / f).string());
      EXPECT_EQ(im.width * im.height, 4) << be << "/" << f;
    }
}

void report_agrees_with_its_sources() {
  const fs::path& out_ = Demo::out_;
  const json r = read_json(out_ / "report.json");
  const json ann = read_json(out_ / "ann.json"), gold = read_json(out_ / "golden.json");
  const json sc = read_json(out_ / "systemc.json"), rtl = read_json(out_ / "rtl.json");
  const json& s = r.at("summary");
  EXPECT_EQ(r.at("T").get<int>(), 8);
  EXPECT_EQ(r.at("scene").at("res").get<int>(), 32);
  EXPECT_TRUE(s.at("bit_exact").get<bool>());
  EXPECT_TRUE(sc.at("bit_exact_vs_golden").get<bool>());
  EXPECT_TRUE(rtl.at("bit_exact_vs_golden").get<bool>());
  EXPECT_TRUE(s.at("cycles_equal_rtl_systemc").get<bool>());
  EXPECT_GT(sc.at("cycles").get<double>(), 0);
  EXPECT_EQ(sc.at("cycles").get<double>(), rtl.at("cycles").get<double>());
  EXPECT_EQ(s.at("cycles_crop_rtl").get<double>(), rtl.at("cycles").get<double>());
  EXPECT_DOUBLE_EQ(s.at("psnr_ann_db").get<double>(), ann.at("psnr_db").get<double>());
  EXPECT_DOUBLE_EQ(s.at("psnr_snn_golden_db").get<double>(), gold.at("psnr_db").get<double>());
  EXPECT_DOUBLE_EQ(s.at("energy_ratio_arch").get<double>(), sc.at("energy_ratio_arch").get<double>());
  // Plausible numbers: images are not blank, energies and rates are positive and finite.
  EXPECT_GT(s.at("psnr_ann_db").get<double>(), 15.0);
  EXPECT_GT(s.at("psnr_snn_golden_db").get<double>(), 5.0);
  for (const char* k : {"energy_j_ann_paper", "energy_j_snn_paper", "energy_ratio_paper", "energy_j_snn_arch_crop",
                        "energy_j_ann_arch_crop", "fps_systemc", "latency_s_per_ray_systemc"}) {
    ASSERT_TRUE(s.at(k).is_number()) << k;
    EXPECT_TRUE(std::isfinite(s.at(k).get<double>()) && s.at(k).get<double>() > 0) << k;
  }
  // Issue 13 acceptance 4: the QCFS model's row (the shipped spheres_qcfs32_signed, T = L = 32).
  EXPECT_EQ(s.at("qcfs_T").get<double>(), 32.0);
  const json qg = read_json(out_ / "qcfs_golden.json"), qa = read_json(out_ / "qcfs_ann.json");
  EXPECT_DOUBLE_EQ(s.at("qcfs_psnr_snn_golden_db").get<double>(), qg.at("psnr_db").get<double>());
  EXPECT_DOUBLE_EQ(s.at("qcfs_psnr_ann_db").get<double>(), qa.at("psnr_db").get<double>());
  EXPECT_DOUBLE_EQ(s.at("qcfs_energy_ratio_paper").get<double>(), qg.at("energy_ratio_paper").get<double>());
  EXPECT_GT(s.at("qcfs_energy_ratio_arch").get<double>(), 0.0);
  EXPECT_NE(slurp(out_ / "summary.md").find("| QCFS `spheres_qcfs32_signed`: PSNR ANN / SNN golden, T=32 (dB) |"),
            std::string::npos);
  // Issue 14 acceptance 4: the best dataflow's arch ratio (the dataflow model on the crop) beside
  // the event one, for both models, read from the golden crop reports with the model's grid.
  for (const std::string pre : {"", "qcfs_"}) {
    const json df = read_json(out_ / (pre + "dataflow.json")).at("dataflow_model");
    EXPECT_DOUBLE_EQ(s.at(pre + "dataflow_best_ratio_arch_model").get<double>(),
                     df.at("best").at("ratio_ann_over_snn").get<double>()) << pre;
    EXPECT_DOUBLE_EQ(s.at(pre + "dataflow_event_ratio_arch_model").get<double>(),
                     df.at("event").at("ratio_ann_over_snn").get<double>()) << pre;
    EXPECT_EQ(s.at(pre + "dataflow_best_window").get<double>(), df.at("best").at("window").get<double>()) << pre;
    EXPECT_EQ(df.at("grid").at("windows").size() * df.at("grid").at("batches").size(), 18u) << pre;
    EXPECT_TRUE(df.at("check").at("equal").get<bool>()) << pre;
    // The best point's SRAM sensitivity: its SNN energy grows with the SRAM energy per bit.
    const json& sens = df.at("best").at("sensitivity");
    EXPECT_LT(sens.at("sram_half").at("snn").get<double>(), df.at("best").at("total").get<double>()) << pre;
    EXPECT_GT(sens.at("sram_double").at("snn").get<double>(), df.at("best").at("total").get<double>()) << pre;
    const std::string line = fmt::format("time_batched W={:.0f} B={:.0f}: {:.4f}x (event in the same model {:.4f}x)",
                                         s.at(pre + "dataflow_best_window").get<double>(),
                                         s.at(pre + "dataflow_best_batch").get<double>(),
                                         s.at(pre + "dataflow_best_ratio_arch_model").get<double>(),
                                         s.at(pre + "dataflow_event_ratio_arch_model").get<double>());
    EXPECT_NE(slurp(out_ / "summary.md").find(line), std::string::npos) << line;
  }
  // Issue 14, parallel steps: the QCFS program on default_ptb through systemc on the crop,
  // bit-exact to golden, priced against its iso-area partner ann_default_ptb.
  const json qp = read_json(out_ / "qcfs_systemc_ptb.json");
  EXPECT_TRUE(qp.at("bit_exact_vs_golden").get<bool>());
  EXPECT_TRUE(s.at("qcfs_ptb_bit_exact_vs_golden").get<bool>());
  EXPECT_EQ(s.at("qcfs_ptb_ann_arch").get<std::string>(), "ann_default_ptb");
  EXPECT_DOUBLE_EQ(s.at("qcfs_ptb_energy_ratio_arch").get<double>(), qp.at("energy_ratio_arch").get<double>());
  EXPECT_EQ(s.at("qcfs_ptb_cycles_crop_systemc").get<double>(), qp.at("cycles").get<double>());
  EXPECT_GT(s.at("qcfs_ptb_cycles_crop_systemc").get<double>(), 0.0);
  const std::string ptb_line = fmt::format("{:.4f}x, {:.0f} cycles", s.at("qcfs_ptb_energy_ratio_arch").get<double>(),
                                           s.at("qcfs_ptb_cycles_crop_systemc").get<double>());
  EXPECT_NE(slurp(out_ / "summary.md").find(ptb_line), std::string::npos) << ptb_line;
  for (const auto& [name, path] : r.at("reports").items()) EXPECT_TRUE(fs::is_regular_file(path.get<std::string>())) << name;
}

}  // namespace

TEST(Demo, TinyJobEndToEnd) {
  Demo::run();
  {
    SCOPED_TRACE("exit status, verdict, table");
    exits_zero_with_the_verdict_and_table();
  }
  if (Demo::rc_ == 0) {
    SCOPED_TRACE("dataset, views, pipeline files");
    writes_the_dataset_views_and_pipeline_files();
    SCOPED_TRACE("report.json against its sources");
    report_agrees_with_its_sources();
  }
  Demo::clean();
}
