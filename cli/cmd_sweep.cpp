// `spikenerf sweep --spec reports/sweeps/NAME.yaml --out DIR`: every design point of the spec's
// Cartesian product, one `spikenerf render` process per point, all cores; resumable
// (reports/src/sweep.hpp). `spikenerf report --in DIR` turns DIR/results.jsonl into a report.
// With `--slurm` the same points run as a Slurm array job (reports/src/slurm.hpp), each task
// through the same point runner; `--collect`, `--resubmit` and `--status` work on its folder.
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "cli/registry.hpp"
#include "reports/src/slurm.hpp"
#include "reports/src/sweep.hpp"
#include "sim/render/progress.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

namespace spikenerf::cli {
namespace {

struct Args {
  std::string spec, out, collect, resubmit, status;
  std::vector<std::string> compare;
  int jobs = -1, task = -1, round = 0;
  bool list = false, quiet = false, slurm = false, dry_run = false, wait = false;
  reports::SlurmOptions slurm_opt;
  double poll_s = 5;
};

// The rounds of DIR, or an error saying the folder has never been submitted.
std::vector<reports::SlurmRound> load_rounds(const std::string& dir) {
  std::vector<reports::SlurmRound> rs;
  for (int r : reports::rounds(dir)) rs.push_back(reports::load_round(dir, r));
  if (rs.empty()) fail("sweep: {} has no Slurm submission (no {}/slurm/round-*.json)", dir, dir);
  return rs;
}

// Refuses to submit while an earlier round still has tasks in the queue: they would run the
// same points twice.
void check_idle(const std::vector<reports::SlurmRound>& rs) {
  const reports::QueueState q = reports::queue_state(rs, false);
  if (!q.squeue_ok) {
    for (const auto& n : q.notes) fmt::print(stderr, "sweep: warning: {}\n", n);
    return;
  }
  if (!q.queued.empty())
    fail("sweep: {} array task(s) of this folder are still queued or running (e.g. {} {}); wait, or scancel them",
         q.queued.size(), q.queued.begin()->first, q.queued.begin()->second);
}

// Writes round `round` over `todo` and submits it unless dry_run.
int submit(const Args& a, const std::string& dir, int round, const std::string& spec_path, const std::string& spec_text,
           const std::string& exe, const reports::SlurmOptions& opt, const std::vector<reports::SweepPoint>& todo,
           size_t total) {
  reports::SlurmRound r = reports::plan_round(round, dir, spec_path, spec_text, exe, opt, todo);
  const std::string script = reports::write_round(r);
  if (a.dry_run) {
    fmt::print("sweep: round {} ({} of {} points, {} array tasks) written, not submitted: {}\n", round, todo.size(),
               total, r.tasks.size(), script);
    fmt::print("  submit it with: sbatch {}   (check it with: sbatch --test-only {})\n", script, script);
    return 0;
  }
  reports::submit_round(r);
  fmt::print("sweep: round {} submitted as job {}: {} of {} points in {} array tasks ({})\n", round, r.job_id,
             todo.size(), total, r.tasks.size(), script);
  fmt::print("  follow it: spikenerf sweep --status {} [--wait]; then: spikenerf sweep --collect {}\n", dir, dir);
  return 0;
}

int run_slurm(const Args& a) {
  const std::string text = read_file(a.spec);
  const reports::SweepSpec s = reports::load_sweep_spec(a.spec);
  const auto points = reports::expand(s);
  reports::SlurmOptions opt = a.slurm_opt;
  if (a.jobs > 0) opt.cpus_per_task = a.jobs;
  reports::validate(opt);
  std::vector<int> rn = reports::rounds(a.out);
  std::vector<reports::SlurmRound> rs;
  for (int r : rn) rs.push_back(reports::load_round(a.out, r));
  if (!a.dry_run && !rs.empty()) check_idle(rs);
  // Resumable as a local sweep: points already in the folder are not submitted again.
  const reports::Collected c = reports::collect(a.out, points, false);
  std::set<std::string> done;
  for (const auto& rec : c.records) done.insert(rec["key"].get<std::string>());
  std::vector<reports::SweepPoint> todo;
  for (const auto& p : points)
    if (!done.count(p.key())) todo.push_back(p);
  if (todo.empty()) {
    fmt::print("sweep {}: all {} points are done in {}; nothing to submit\n", s.name, points.size(), a.out);
    return 0;
  }
  // A round written by --dry-run and never submitted is replaced, not kept beside the new one.
  const int round = rs.empty() ? 1 : rs.back().job_id.empty() ? rs.back().round : rs.back().round + 1;
  return submit(a, a.out, round, a.spec, text, reports::this_executable(), opt, todo, points.size());
}

int run_task(const Args& a) {
  std::vector<int> rn = reports::rounds(a.out);
  const int round = a.round > 0 ? a.round : rn.empty() ? 0 : rn.back();
  if (round <= 0) fail("sweep --task: {} has no Slurm plan (no {}/slurm/round-*.json)", a.out, a.out);
  const reports::SlurmRound r = reports::load_round(a.out, round);
  reports::SweepSpec s = reports::round_spec(r);
  s.jobs = a.jobs > 0 ? a.jobs : r.opt.cpus_per_task;
  const auto pts = reports::task_points(r, s, a.task);
  const std::string shard = reports::shard_path(r.out_dir, round, a.task);
  const auto st = reports::run_points(s, pts, shard, reports::shard_failures_path(r.out_dir, round, a.task),
                                      reports::process_runner(s, reports::this_executable(), r.out_dir), !a.quiet);
  fmt::print("sweep {} round {} task {}: {} points, {} already done, {} ran, {} failed -> {}\n", s.name, round, a.task,
             st.points, st.skipped, st.ran, st.failed, shard);
  return st.failed ? 1 : 0;
}

int print_collect(const std::string& dir, const reports::Collected& c, const std::string& name) {
  fmt::print("sweep {}: {} points: {} done, {} failed, {} missing -> {}/results.jsonl\n", name, c.points,
             c.records.size(), c.failed.size(), c.missing.size(), dir);
  for (const auto& [k, e] : c.failed)
    fmt::print("  failed  {} ({}): {}\n", k, c.where.count(k) ? c.where.at(k) : "local", e);
  size_t shown = 0;
  for (const auto& k : c.missing)
    if (shown++ < 50) fmt::print("  missing {} ({})\n", k, c.where.count(k) ? c.where.at(k) : "never submitted");
  if (c.missing.size() > 50) fmt::print("  ... and {} more missing\n", c.missing.size() - 50);
  if (!c.failed.empty() || !c.missing.empty()) fmt::print("  run them again: spikenerf sweep --resubmit {}\n", dir);
  return c.failed.empty() && c.missing.empty() ? 0 : 1;
}

int run_collect(const std::string& dir) {
  const auto rs = load_rounds(dir);
  const reports::SweepSpec s = reports::round_spec(rs.back());
  return print_collect(dir, reports::collect(dir, reports::expand(s), true), s.name);
}

int run_resubmit(const Args& a, const CLI::App& sub) {
  const std::string dir = a.resubmit;
  const auto rs = load_rounds(dir);
  const reports::SlurmRound& last = rs.back();
  if (!a.dry_run) check_idle(rs);
  const reports::SweepSpec s = reports::round_spec(last);
  const auto points = reports::expand(s);
  const reports::Collected c = reports::collect(dir, points, true);
  std::vector<reports::SweepPoint> todo;
  for (const auto& p : points)
    if (c.failed.count(p.key()) || std::find(c.missing.begin(), c.missing.end(), p.key()) != c.missing.end())
      todo.push_back(p);
  if (todo.empty()) {
    fmt::print("sweep {}: all {} points are done in {}; nothing to resubmit\n", s.name, points.size(), dir);
    return 0;
  }
  // The last round's options, except those given on this command line.
  reports::SlurmOptions opt = last.opt;
  if (sub.count("--partition")) opt.partition = a.slurm_opt.partition;
  if (sub.count("--time")) opt.time = a.slurm_opt.time;
  if (sub.count("--array-max")) opt.array_max = a.slurm_opt.array_max;
  if (sub.count("--points-per-task")) opt.points_per_task = a.slurm_opt.points_per_task;
  if (sub.count("--sbatch-arg")) opt.sbatch_args = a.slurm_opt.sbatch_args;
  if (a.jobs > 0) opt.cpus_per_task = a.jobs;
  fmt::print("sweep {}: resubmitting {} failed and {} missing of {} points\n", s.name, c.failed.size(),
             c.missing.size(), points.size());
  const int round = last.job_id.empty() ? last.round : last.round + 1;
  return submit(a, dir, round, last.spec_path, last.spec_text, last.exe, opt, todo, points.size());
}

// Two result folders point by point (e.g. a local --jobs 1 run and the same sweep on Slurm).
int run_compare(const std::string& da, const std::string& db) {
  const reports::Comparison c = reports::compare_results(da, db);
  for (const auto& k : c.only_a) fmt::print("  only in {}: {}\n", da, k);
  for (const auto& k : c.only_b) fmt::print("  only in {}: {}\n", db, k);
  for (const auto& [k, names] : c.differ) {
    std::string n;
    for (const auto& x : names) n += (n.empty() ? "" : ", ") + x;
    fmt::print("  differs {}: {}\n", k, n);
  }
  fmt::print(
      "sweep --compare: {} points in both, {} deterministic values compared, {} differ, {} + {} in one folder only: "
      "{}\n",
      c.points, c.values, c.differ.size(), c.only_a.size(), c.only_b.size(), c.same() ? "identical" : "DIFFERENT");
  return c.same() ? 0 : 1;
}

int run_status(const Args& a) {
  const std::string dir = a.status;
  const auto rs = load_rounds(dir);
  const reports::SweepSpec s = reports::round_spec(rs.back());
  const auto points = reports::expand(s);
  if (a.wait) {
    // Until no task of any round is queued; the bar counts finished points.
    size_t shown = reports::collect(dir, points, false).records.size();
    render::Progress bar("sweep " + s.name + " (slurm)", points.size(), "points", !a.quiet);
    bar.add(shown);
    for (;;) {
      const reports::QueueState q = reports::queue_state(rs, false);
      if (!q.squeue_ok) fail("sweep --status --wait: {}", q.notes.empty() ? "squeue failed" : q.notes.front());
      const size_t now = reports::collect(dir, points, false).records.size();
      if (now > shown) bar.add(now - shown);
      shown = std::max(shown, now);
      if (q.queued.empty()) break;
      std::this_thread::sleep_for(std::chrono::duration<double>(a.poll_s));
    }
    bar.finish();
  }
  const reports::Collected c = reports::collect(dir, points, false);
  const reports::QueueState q = reports::queue_state(rs, true);
  std::string text = reports::status_text(rs, c, q);
  fmt::print("sweep {} in {}: {}", s.name, dir, text);
  return 0;
}

Registrar reg(
    "sweep",
    "run a design-space sweep (reports/sweeps/*.yaml) here or as a Slurm array job; resumable, one JSON line per point",
    [](CLI::App& sub) {
      auto a = std::make_shared<Args>();
      sub.add_option("--spec", a->spec, "sweep spec (YAML; docs/reports.md)");
      sub.add_option("--out", a->out, "output folder (results.jsonl, work/; with --slurm also slurm/ and shards/)");
      sub.add_option("--jobs", a->jobs,
                     "parallel points (default: the spec's, 0 = every core); with --slurm: CPUs and workers per array "
                     "task (default 1)")
          ->check(CLI::Range(0, 1024));
      sub.add_flag("--list", a->list, "print the points and exit");
      sub.add_flag("--quiet", a->quiet, "no progress bar");
      auto* slurm =
          sub.add_flag("--slurm", a->slurm,
                       "write an sbatch array script into OUT/slurm and submit it (one task per chunk of points)");
      sub.add_option("--partition", a->slurm_opt.partition, "Slurm partition (default: the cluster's)");
      sub.add_option("--time", a->slurm_opt.time,
                     "wall-time limit per array task, HH:MM:SS (default: the partition's)");
      sub.add_option("--array-max", a->slurm_opt.array_max,
                     "at most K array tasks running at once (--array=0-N%K; 0 = no limit)")
          ->check(CLI::Range(0, 1000000));
      sub.add_option("--points-per-task", a->slurm_opt.points_per_task, "consecutive points per array task (default 1)")
          ->check(CLI::Range(1, 1000000));
      sub.add_option("--sbatch-arg", a->slurm_opt.sbatch_args,
                     "one more #SBATCH option, e.g. --sbatch-arg=--account=proj (repeatable)");
      sub.add_flag("--dry-run", a->dry_run, "with --slurm or --resubmit: write the script and plan, do not submit");
      auto* task =
          sub.add_option("--task", a->task, "run array task I of OUT's Slurm plan (what the sbatch script runs)")
              ->check(CLI::Range(0, 10000000));
      sub.add_option("--round", a->round, "with --task: the submission round (default: the latest)")
          ->check(CLI::Range(1, 1000000));
      auto* col = sub.add_option(
          "--collect", a->collect,
          "merge DIR's Slurm shards into DIR/results.jsonl; list failed and missing points (exit 1 if any)");
      auto* res =
          sub.add_option("--resubmit", a->resubmit, "submit DIR's failed and missing points again as a new round");
      auto* sta =
          sub.add_option("--status", a->status, "points done/failed/missing and the array tasks' squeue/sacct state");
      auto* cmp = sub.add_option("--compare", a->compare,
                                 "compare DIR_A and DIR_B's results.jsonl point by point on every deterministic key "
                                 "(not wall times; exit 1 if they differ)")
                      ->expected(2);
      sub.add_flag("--wait", a->wait, "with --status: first wait until no array task of DIR is queued or running");
      sub.add_option("--poll", a->poll_s, "with --status --wait: seconds between squeue polls (default 5)")
          ->check(CLI::Range(0.1, 3600.0));
      col->excludes(res)->excludes(sta)->excludes(task)->excludes(slurm);
      res->excludes(sta)->excludes(task)->excludes(slurm);
      sta->excludes(task)->excludes(slurm);
      cmp->excludes(col)->excludes(res)->excludes(sta)->excludes(task)->excludes(slurm);
      task->excludes(slurm);
      return [a, &sub]() -> int {
        if (!a->compare.empty()) return run_compare(a->compare[0], a->compare[1]);
        if (!a->collect.empty()) return run_collect(a->collect);
        if (!a->resubmit.empty()) return run_resubmit(*a, sub);
        if (!a->status.empty()) return run_status(*a);
        if (a->out.empty()) fail("sweep: --out DIR is required (or one of --collect, --resubmit, --status DIR)");
        if (a->task >= 0) return run_task(*a);
        if (a->spec.empty()) fail("sweep: --spec FILE.yaml is required");
        if (a->slurm) return run_slurm(*a);
        if (a->dry_run) fail("sweep: --dry-run needs --slurm or --resubmit");
        reports::SweepSpec s = reports::load_sweep_spec(a->spec);
        if (a->jobs >= 0) s.jobs = a->jobs;
        const auto points = reports::expand(s);
        if (a->list) {
          for (const auto& p : points) fmt::print("{}\n", p.key());
          return 0;
        }
        const auto st = reports::run_sweep(s, points, a->out,
                                           reports::process_runner(s, reports::this_executable(), a->out), !a->quiet);
        fmt::print("sweep {}: {} points, {} already done, {} ran, {} failed -> {}/results.jsonl\n", s.name, st.points,
                   st.skipped, st.ran, st.failed, a->out);
        if (st.failed) fmt::print("  failures: {}/failures.jsonl (re-run the same command to retry them)\n", a->out);
        return st.failed ? 1 : 0;
      };
    });

}  // namespace
}  // namespace spikenerf::cli
