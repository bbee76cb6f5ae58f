// The Slurm side of `spikenerf sweep` without a Slurm (tests/slurm/sweep_slurm.sh runs the real
// one): chunking, the sbatch script, options checks, task points, spec-relative paths, and
// --collect merging shards (torn lines, failures, other sweeps' lines in the same folder).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "reports/src/slurm.hpp"
#include "reports/src/sweep.hpp"
#include "tests/workloads/temp_dirs.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

using namespace spikenerf;
using namespace spikenerf::reports;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kSpec = R"(
name: t
scenes:
  - {name: a, data: data/a, ann: a.safetensors}
T: [8, 16, 32, 64, 128, 256, 512]
backend: [golden]
)";

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string tmpdir(const std::string& tag) { return spikenerf::testing::temp_dir("spikenerf_slurm", tag, true); }

// A round of the 7-point spec in `dir`, written to disk (plan and script).
SlurmRound written_round(const std::string& dir, int points_per_task) {
  write_file_atomic(dir + "/spec.yaml", kSpec);
  SlurmOptions o;
  o.points_per_task = points_per_task;
  const SweepSpec s = load_sweep_spec(dir + "/spec.yaml");
  SlurmRound r = plan_round(1, dir + "/out", dir + "/spec.yaml", kSpec, "/opt/it's/spikenerf", o, expand(s));
  write_round(r);
  return r;
}

}  // namespace

TEST(SlurmPlan, ChunksPointsInOrderAndWritesTheArrayScript) {
  const std::string dir = tmpdir("plan");
  SlurmRound r = written_round(dir, 3);
  ASSERT_EQ(r.tasks.size(), 3u);  // 7 points, 3 per task: 3 + 3 + 1
  EXPECT_EQ(r.tasks[0].size(), 3u);
  EXPECT_EQ(r.tasks[2].size(), 1u);
  EXPECT_EQ(r.tasks[0][0], "a|golden|T8|tt8|poisson|w16|v32|default");
  EXPECT_EQ(r.tasks[2][0], "a|golden|T512|tt512|poisson|w16|v32|default");
  r.opt.array_max = 2;
  r.opt.partition = "gpu";
  r.opt.time = "01:30:00";
  r.opt.sbatch_args = {"--account=proj"};
  const std::string sh = sbatch_script(r);
  EXPECT_NE(sh.find("#SBATCH --array=0-2%2\n"), std::string::npos) << sh;
  EXPECT_NE(sh.find("#SBATCH --partition=gpu\n"), std::string::npos);
  EXPECT_NE(sh.find("#SBATCH --time=01:30:00\n"), std::string::npos);
  EXPECT_NE(sh.find("#SBATCH --account=proj\n"), std::string::npos);
  EXPECT_NE(sh.find("#SBATCH --output=" + r.out_dir + "/slurm/logs/r1-t%a.out\n"), std::string::npos);
  // The binary's quote survives the shell; the task gets its round and array index.
  EXPECT_NE(sh.find("exec '/opt/it'\\''s/spikenerf' sweep --out '" + r.out_dir +
                    "' --round 1 --task \"$SLURM_ARRAY_TASK_ID\" --quiet\n"),
            std::string::npos)
      << sh;
  // The plan reads back as written, and the task sees its own points.
  const SlurmRound back = load_round(dir + "/out", 1);
  EXPECT_EQ(back.tasks, r.tasks);
  EXPECT_EQ(back.spec_text, kSpec);
  const auto pts = task_points(back, round_spec(back), 1);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[0].T, 64);
  EXPECT_THAT([&] { task_points(back, round_spec(back), 3); }, ThrowsMessage<Error>(HasSubstr("has tasks 0..2")));
  SlurmRound other = back;
  other.tasks[0][0] = "a|golden|T9|tt9|poisson|w16|v32|default";
  EXPECT_THAT([&] { task_points(other, round_spec(other), 0); },
              ThrowsMessage<Error>(HasSubstr("which its spec does not have")));
  EXPECT_EQ(rounds(dir + "/out"), std::vector<int>{1});
}

TEST(SlurmPlan, RejectsBadOptionsNamingTheFlag) {
  SlurmOptions o;
  o.time = "5 minutes";
  EXPECT_THAT([&] { validate(o); }, ThrowsMessage<Error>(HasSubstr("--time '5 minutes'")));
  o = SlurmOptions{};
  o.points_per_task = 0;
  EXPECT_THAT([&] { validate(o); }, ThrowsMessage<Error>(HasSubstr("--points-per-task")));
  o = SlurmOptions{};
  o.partition = "a b";
  EXPECT_THAT([&] { validate(o); }, ThrowsMessage<Error>(HasSubstr("--partition 'a b'")));
  o = SlurmOptions{};
  o.sbatch_args = {"account=x"};
  EXPECT_THAT([&] { validate(o); }, ThrowsMessage<Error>(HasSubstr("--sbatch-arg 'account=x'")));
  for (const char* t : {"30", "10:00", "01:00:00", "2-00", "1-12:00:00"}) {
    o = SlurmOptions{};
    o.time = t;
    EXPECT_NO_THROW(validate(o)) << t;
  }
}

TEST(SweepSpec, PathsRelativeToTheSpecFolder) {
  const std::string y = std::string(kSpec) + "paths_relative_to: spec\n";
  const SweepSpec s = parse_sweep_spec(y, "/x/specs/t.yaml", "", "/x/specs");
  EXPECT_EQ(s.scenes[0].data, "/x/specs/data/a");
  EXPECT_EQ(s.scenes[0].ann, "/x/specs/a.safetensors");
  // Without the key paths stay relative to the cwd, as before.
  EXPECT_EQ(parse_sweep_spec(kSpec, "/x/specs/t.yaml", "", "/x/specs").scenes[0].data, "data/a");
  EXPECT_THAT([&] { parse_sweep_spec(y, "t.yaml", ""); },
              ThrowsMessage<Error>(HasSubstr("paths relative to the spec need")));
  EXPECT_THAT([&] { parse_sweep_spec(std::string(kSpec) + "paths_relative_to: home\n", "t.yaml", ""); },
              ThrowsMessage<Error>(HasSubstr("paths_relative_to: 'home' is not one of cwd, spec")));
  // load_sweep_spec gives the file's folder.
  const std::string dir = tmpdir("rel");
  write_file_atomic(dir + "/t.yaml", y);
  EXPECT_EQ(load_sweep_spec(dir + "/t.yaml").scenes[0].data, dir + "/data/a");
}

TEST(SlurmCollect, MergesShardsAndNamesFailedAndMissingPoints) {
  const std::string dir = tmpdir("collect");
  const SlurmRound r = written_round(dir, 3);
  const std::string out = r.out_dir;
  const SweepSpec s = round_spec(r);
  const auto pts = expand(s);
  // Task 0 ran through run_points (the code a Slurm task runs); point 2 fails.
  const auto t0 = task_points(r, s, 0);
  SweepSpec one = s;
  one.jobs = 1;
  run_points(
      one, t0, shard_path(out, 1, 0), shard_failures_path(out, 1, 0),
      [](const SweepPoint& p) -> json {
        if (p.T == 32) throw Error("render failed (exit 1)");
        return json{{"psnr_db", p.T}};
      },
      false);
  // Task 1 was killed: one complete line, then half a line.
  append_line(shard_path(out, 1, 1), json{{"key", pts[3].key()}, {"psnr_db", 64}}.dump());
  { std::ofstream(shard_path(out, 1, 1), std::ios::app) << "{\"key\": \"" << pts[4].key() << "\", \"psn"; }
  // Task 2 never ran. The folder also holds another sweep's line, which must survive.
  append_line(out + "/results.jsonl", json{{"key", "other|ann|T0|tt0||w0|v0|"}, {"psnr_db", 1}}.dump());

  Collected c = collect(out, pts, true);
  EXPECT_EQ(c.points, 7u);
  ASSERT_EQ(c.records.size(), 3u);
  EXPECT_EQ(c.records[0]["key"], pts[0].key());
  EXPECT_EQ(c.records[1]["key"], pts[1].key());
  EXPECT_EQ(c.records[2]["key"], pts[3].key());
  ASSERT_EQ(c.failed.size(), 1u);
  EXPECT_EQ(c.failed.begin()->first, pts[2].key());
  EXPECT_NE(c.failed.begin()->second.find("render failed"), std::string::npos);
  EXPECT_EQ(c.missing, (std::vector<std::string>{pts[4].key(), pts[5].key(), pts[6].key()}));
  EXPECT_EQ(c.where.at(pts[6].key()), "round 1 task 2");
  // The merged file: this sweep's points in order, then the other sweep's line.
  const auto merged = read_records(out + "/results.jsonl", false);
  ASSERT_EQ(merged.size(), 4u);
  EXPECT_EQ(merged[2]["key"], pts[3].key());
  EXPECT_EQ(merged[3]["key"], "other|ann|T0|tt0||w0|v0|");
  EXPECT_EQ(read_records(out + "/failures.jsonl", false).size(), 1u);
  // The status text names the lost task and the folder to resubmit.
  SlurmRound submitted = r;
  submitted.job_id = "41";
  const std::string st = status_text({submitted}, c, QueueState{});
  EXPECT_NE(st.find("7 points: 3 done, 1 failed, 3 missing"), std::string::npos) << st;
  EXPECT_NE(st.find("ended with points missing, 1/3 points done: task 1"), std::string::npos) << st;
  EXPECT_NE(st.find("--resubmit " + out), std::string::npos) << st;

  // Round 2 finishes the rest; a failed point that now succeeds leaves failures.jsonl.
  write_round(
      plan_round(2, out, dir + "/spec.yaml", kSpec, "/bin/true", SlurmOptions{}, {pts[2], pts[4], pts[5], pts[6]}));
  const SlurmRound r2 = load_round(out, 2);
  for (int t = 0; t < 4; ++t)
    run_points(
        one, task_points(r2, s, t), shard_path(out, 2, t), shard_failures_path(out, 2, t),
        [](const SweepPoint& p) {
          return json{{"psnr_db", p.T}};
        },
        false);
  c = collect(out, pts, true);
  EXPECT_EQ(c.records.size(), 7u);
  EXPECT_TRUE(c.failed.empty());
  EXPECT_TRUE(c.missing.empty());
  EXPECT_EQ(read_records(out + "/results.jsonl", false).size(), 8u);
  EXPECT_TRUE(read_records(out + "/failures.jsonl", false).empty());
  // Collecting again changes nothing.
  const std::string before = read_file(out + "/results.jsonl");
  collect(out, pts, true);
  EXPECT_EQ(read_file(out + "/results.jsonl"), before);
}
