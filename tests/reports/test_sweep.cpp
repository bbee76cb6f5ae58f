// Sweep spec parsing, point expansion, and resume after a kill: no corrupt and no duplicate
// result lines, finished points skipped.
#include "reports/src/sweep.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

using namespace spikenerf;
using namespace spikenerf::reports;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kSpec = R"(
name: t
scenes:
  - {name: a, data: data/a, ann: a.safetensors}
  - {name: b, data: data/b, ann: b.safetensors}
T: [8, 16]
t_temp: [0, 12]
coding: [poisson]
weight_bits: [8, 16]
backend: [ann, reference, golden]
)";

std::string tmpdir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / fmt::format("spikenerf_sweep_{}_{}", name, ::getpid());
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::vector<std::string> lines(const std::string& path) {
  std::vector<std::string> v;
  std::ifstream f(path);
  for (std::string l; std::getline(f, l);) v.push_back(l);
  return v;
}

// A runner that takes a little time per point and records a fake report.
PointRunner slow_runner(int ms) {
  return [ms](const SweepPoint& p) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    return json{{"schema", "test"}, {"psnr_db", p.T * 0.5}, {"padding", std::string(3000, 'x')}};
  };
}

}  // namespace

TEST(SweepSpec, ExpandsAndNormalises) {
  const SweepSpec s = parse_sweep_spec(kSpec, "t.yaml", "/base");
  EXPECT_EQ(s.scenes[1].data, "/base/data/b");
  const auto pts = expand(s);
  // Per scene: ann once; reference T×t_temp with 12 > 8 dropped: (8,8),(16,16),(16,12) = 3;
  // golden adds weight bits: 3 × 2 = 6. Two scenes: 2 × (1 + 3 + 6) = 20.
  EXPECT_EQ(pts.size(), 20u);
  std::set<std::string> keys;
  for (const auto& p : pts) EXPECT_TRUE(keys.insert(p.key()).second) << p.key();
  EXPECT_TRUE(keys.count("a|golden|T16|tt12|poisson|w8|v32|default"));
  EXPECT_TRUE(keys.count("a|ann|T0|tt0||w0|v0|"));
}

TEST(SweepSpec, RejectsBadSpecsWithTheKey) {
  auto err = [](const std::string& y) {
    try {
      parse_sweep_spec(y, "x.yaml", "");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("scenes: [{name: a, data: d, ann: m}]\nbogus: 1\n").find("unknown key 'bogus'"), std::string::npos);
  EXPECT_NE(err("scenes: [{name: a, data: d, ann: m}]\nT: [0]\n").find("x.yaml: T: 0 is outside"), std::string::npos);
  EXPECT_NE(err("scenes: [{name: a, data: d, ann: m}]\nbackend: [gpu]\n").find("'gpu' is not one of"), std::string::npos);
  EXPECT_NE(err("T: [1]\n").find("'scenes' must be"), std::string::npos);
  EXPECT_NE(err("scenes: [{name: a, data: d}]\n").find("needs name, data and ann"), std::string::npos);
}

TEST(SweepResume, TornLastLineIsCutAndThePointRerun) {
  const std::string dir = tmpdir("torn");
  const SweepSpec s = parse_sweep_spec(kSpec, "t.yaml", "");
  const auto pts = expand(s);
  const std::string res = dir + "/results.jsonl";
  append_line(res, json{{"key", pts[0].key()}, {"psnr_db", 1}}.dump());
  { std::ofstream(res, std::ios::app) << "{\"key\": \"" << pts[1].key() << "\", \"psn"; }  // torn
  int calls = 0;
  std::map<std::string, int> ran;
  SweepSpec one = s;
  one.jobs = 1;
  const SweepStats st = run_sweep(one, pts, dir, [&](const SweepPoint& p) {
    ++calls;
    ran[p.key()]++;
    return json{{"ok", true}};
  }, false);
  EXPECT_EQ(st.skipped, 1u);
  EXPECT_EQ(st.ran, pts.size() - 1);
  EXPECT_EQ(ran.count(pts[0].key()), 0u);
  EXPECT_EQ(ran[pts[1].key()], 1);
  const auto ls = lines(res);
  EXPECT_EQ(ls.size(), pts.size());
  std::set<std::string> keys;
  for (const auto& l : ls) EXPECT_TRUE(keys.insert(json::parse(l).at("key").get<std::string>()).second);
  // A second run finds everything done.
  const SweepStats again = run_sweep(one, pts, dir, [&](const SweepPoint&) -> json { throw Error("must not run"); }, false);
  EXPECT_EQ(again.skipped, pts.size());
  EXPECT_EQ(again.ran, 0u);
  fs::remove_all(dir);
}

TEST(SweepResume, CorruptMiddleLineIsAnError) {
  const std::string dir = tmpdir("corrupt");
  const std::string res = dir + "/results.jsonl";
  { std::ofstream(res) << "{\"key\":\"a\"}\nnot json\n{\"key\":\"b\"}\n"; }
  try {
    repair_and_read_keys(res);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2 is not valid JSON"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The real thing: a child process runs the sweep with 2 workers and is SIGKILLed mid-way;
// the parent resumes. Every point ends up exactly once and every line parses.
// The kill comes from inside the child: the point runner SIGKILLs its own process when it is
// entered for the (3 + round)-th time in that run, so the other worker may be mid-append
// and at most 2 + round new lines land per round, whatever the machine's load.
TEST(SweepResume, SurvivesSigkill) {
  const std::string dir = tmpdir("kill");
  SweepSpec s = parse_sweep_spec(kSpec, "t.yaml", "");
  s.jobs = 2;
  const auto pts = expand(s);
  const std::string res = dir + "/results.jsonl";
  for (int round = 0; round < 3; ++round) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::atomic<int> entered{0};
      const PointRunner slow = slow_runner(5);
      run_sweep(s, pts, dir, [&](const SweepPoint& p) {
        if (++entered == 3 + round) ::kill(::getpid(), SIGKILL);
        return slow(p);
      }, false);
      _exit(0);  // reached only if the sweep ran out of points first: the parent fails on it
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "round " << round << " was not killed";
    ASSERT_NO_THROW(repair_and_read_keys(res)) << "round " << round;
  }
  const size_t before = lines(res).size();
  EXPECT_GT(before, 0u);
  EXPECT_LT(before, pts.size()) << "the kills came too late to test anything";
  const SweepStats st = run_sweep(s, pts, dir, slow_runner(0), false);
  EXPECT_EQ(st.skipped, before);
  const auto ls = lines(res);
  ASSERT_EQ(ls.size(), pts.size());
  std::set<std::string> keys;
  for (const auto& l : ls) {
    const json j = json::parse(l);  // throws on a corrupt line
    EXPECT_TRUE(keys.insert(j.at("key").get<std::string>()).second) << "duplicate " << j.at("key");
  }
  for (const auto& p : pts) EXPECT_TRUE(keys.count(p.key())) << p.key();
  fs::remove_all(dir);
}

// What two runs of a point must agree on: timing keys go at any depth, the run's own folder in
// paths becomes <OUT>, every other value stays (so a changed PSNR still shows).
TEST(SweepCompare, DeterministicRecordDropsTimingAndTheOutFolder) {
  const json a = {{"key", "k"},        {"psnr_db", 20.5},  {"wall_s", 1.0},
                  {"backend_s", 0.5},  {"golden_s", 0.1},  {"sim_samples_per_s", 9.0},
                  {"ann", {{"psnr_db", 21.0}, {"wall_s", 0.2}}},
                  {"program", "/x/a/work/spheres/prog.snp"}, {"data", "/x/a-data/d"}};
  json b = a;
  b["wall_s"] = 2.0;
  b["ann"]["wall_s"] = 0.3;
  b["sim_samples_per_s"] = 1.0;
  b["program"] = "/y/b/work/spheres/prog.snp";
  const json da = deterministic_record(a, "/x/a"), db = deterministic_record(b, "/y/b");
  EXPECT_EQ(da, db);
  EXPECT_EQ(da["program"], "<OUT>/work/spheres/prog.snp");
  EXPECT_EQ(da["data"], "/x/a-data/d");  // only the folder itself, not a name that starts like it
  EXPECT_FALSE(da.contains("wall_s"));
  EXPECT_FALSE(da["ann"].contains("wall_s"));
  EXPECT_EQ(da["ann"]["psnr_db"], 21.0);
  b["psnr_db"] = 20.25;
  EXPECT_NE(deterministic_record(b, "/y/b"), da);
  b = a;
  b["ann"]["psnr_db"] = 0;
  EXPECT_NE(deterministic_record(b, "/x/a"), da);
}

TEST(SweepCompare, NamesPointsAndKeysThatDiffer) {
  const std::string da = tmpdir("cmp_a"), db = tmpdir("cmp_b");
  auto rec = [](const std::string& k, double psnr, double wall, const std::string& dir) {
    return json{{"key", k}, {"psnr_db", psnr}, {"wall_s", wall}, {"program", dir + "/work/p.snp"}}.dump();
  };
  append_line(da + "/results.jsonl", rec("p1", 20, 1, da));
  append_line(da + "/results.jsonl", rec("p2", 21, 1, da));
  append_line(da + "/results.jsonl", rec("p3", 22, 1, da));
  append_line(db + "/results.jsonl", rec("p2", 21, 5, db));  // other order, other wall time
  append_line(db + "/results.jsonl", rec("p1", 20, 3, db));
  Comparison c = compare_results(da, db);
  EXPECT_EQ(c.points, 2u);
  EXPECT_EQ(c.values, 6u);  // key, psnr_db, program of each
  EXPECT_TRUE(c.differ.empty());
  EXPECT_EQ(c.only_a, std::vector<std::string>{"p3"});
  EXPECT_FALSE(c.same());
  append_line(db + "/results.jsonl", rec("p3", 22.5, 1, db));
  c = compare_results(da, db);
  EXPECT_EQ(c.differ.size(), 1u);
  EXPECT_EQ(c.differ["p3"], std::vector<std::string>{"psnr_db"});
  fs::remove_all(da);
  fs::remove_all(db);
}
