#include "reports/src/slurm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

namespace spikenerf::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string abs_path(const std::string& p) { return fs::absolute(p).lexically_normal().string(); }

// The text after the last newline-terminated non-empty line: what a tool said last.
std::string last_words(const std::string& out) {
  std::istringstream in(out);
  std::string l, last;
  while (std::getline(in, l))
    if (!l.empty()) last = l;
  return last.empty() ? "(no output)" : last;
}

std::vector<std::string> split_lines(const std::string& out) {
  std::vector<std::string> v;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) v.push_back(l);
  return v;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A value on an `#SBATCH` line: sbatch splits those lines at blanks and expands % patterns.
void check_sbatch_value(const std::string& v, const std::string& what) {
  for (char c : v)
    if (std::isspace(static_cast<unsigned char>(c)) || c == '%' || c == '\'' || c == '"')
      fail("sweep --slurm: {} '{}' holds a blank, %, or quote, which an #SBATCH line cannot carry", what, v);
}

// "1,3-5,7" for the task numbers of one state.
std::string ranges(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    s += (s.empty() ? "" : ",") + (j == i ? std::to_string(v[i]) : fmt::format("{}-{}", v[i], v[j]));
    i = j + 1;
  }
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Options and plans

json to_json(const SlurmOptions& o) {
  return json{{"partition", o.partition},         {"time", o.time},
              {"array_max", o.array_max},         {"points_per_task", o.points_per_task},
              {"cpus_per_task", o.cpus_per_task}, {"sbatch_args", o.sbatch_args}};
}

SlurmOptions slurm_options_from_json(const json& j, const std::string& where) {
  SlurmOptions o;
  try {
    o.partition = j.at("partition").get<std::string>();
    o.time = j.at("time").get<std::string>();
    o.array_max = j.at("array_max").get<int>();
    o.points_per_task = j.at("points_per_task").get<int>();
    o.cpus_per_task = j.at("cpus_per_task").get<int>();
    o.sbatch_args = j.at("sbatch_args").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    fail("{}: options: {}", where, e.what());
  }
  return o;
}

void validate(const SlurmOptions& o) {
  if (!o.partition.empty()) check_sbatch_value(o.partition, "--partition");
  // sbatch's time formats: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
  static const std::regex time_re(R"(^(\d+-)?\d+(:\d+){0,2}$)");
  if (!o.time.empty() && !std::regex_match(o.time, time_re))
    fail("sweep --slurm: --time '{}' is not a Slurm time (HH:MM:SS, MM, D-HH:MM:SS, ...)", o.time);
  if (o.array_max < 0) fail("sweep --slurm: --array-max {} must be >= 0 (0: no limit)", o.array_max);
  if (o.points_per_task < 1) fail("sweep --slurm: --points-per-task {} must be >= 1", o.points_per_task);
  if (o.cpus_per_task < 1) fail("sweep --slurm: --jobs {} must be >= 1 per task", o.cpus_per_task);
  for (const auto& a : o.sbatch_args)
    if (a.empty() || a[0] != '-' || a.find('\n') != std::string::npos)
      fail("sweep --slurm: --sbatch-arg '{}' must be one sbatch option (e.g. --account=proj)", a);
}

std::string round_plan_path(const std::string& out_dir, int round) {
  return fmt::format("{}/slurm/round-{}.json", out_dir, round);
}
std::string round_script_path(const std::string& out_dir, int round) {
  return fmt::format("{}/slurm/round-{}.sbatch", out_dir, round);
}
std::string shard_path(const std::string& out_dir, int round, int task) {
  return fmt::format("{}/shards/r{}-t{}.jsonl", out_dir, round, task);
}
std::string shard_failures_path(const std::string& out_dir, int round, int task) {
  return fmt::format("{}/shards/r{}-t{}.failures.jsonl", out_dir, round, task);
}

std::vector<int> rounds(const std::string& out_dir) {
  std::vector<int> v;
  const fs::path d = fs::path(out_dir) / "slurm";
  std::error_code ec;
  if (!fs::is_directory(d, ec)) return v;
  static const std::regex re(R"(^round-([0-9]{1,6})\.json$)");
  for (const auto& e : fs::directory_iterator(d)) {
    std::smatch m;
    const std::string n = e.path().filename().string();
    if (std::regex_match(n, m, re)) v.push_back(std::stoi(m[1]));
  }
  std::sort(v.begin(), v.end());
  return v;
}

SlurmRound load_round(const std::string& out_dir, int round) {
  const std::string path = round_plan_path(out_dir, round);
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {
    fail("{}: not valid JSON: {}", path, e.what());
  }
  SlurmRound r;
  try {
    if (j.at("schema") != "spikenerf.sweep_slurm.v1") fail("{}: schema is not spikenerf.sweep_slurm.v1", path);
    r.round = j.at("round").get<int>();
    r.out_dir = j.at("out_dir").get<std::string>();
    r.spec_path = j.at("spec_path").get<std::string>();
    r.spec_dir = j.at("spec_dir").get<std::string>();
    r.spec_text = j.at("spec_text").get<std::string>();
    r.cwd = j.at("cwd").get<std::string>();
    r.exe = j.at("exe").get<std::string>();
    r.opt = slurm_options_from_json(j.at("options"), path);
    r.tasks = j.at("tasks").get<std::vector<std::vector<std::string>>>();
    r.job_id = j.at("job_id").get<std::string>();
  } catch (const json::exception& e) {
    fail("{}: {}", path, e.what());
  }
  if (r.round != round) fail("{}: says round {}", path, r.round);
  // The folder may have moved (or be mounted elsewhere on this host): the folder asked for wins.
  r.out_dir = abs_path(out_dir);
  return r;
}

void save_round(const SlurmRound& r) {
  const json j{{"schema", "spikenerf.sweep_slurm.v1"},
               {"round", r.round},
               {"out_dir", r.out_dir},
               {"spec_path", r.spec_path},
               {"spec_dir", r.spec_dir},
               {"spec_text", r.spec_text},
               {"cwd", r.cwd},
               {"exe", r.exe},
               {"options", to_json(r.opt)},
               {"tasks", r.tasks},
               {"job_id", r.job_id}};
  write_file_atomic(round_plan_path(r.out_dir, r.round), j.dump(1) + "\n");
}

SweepSpec round_spec(const SlurmRound& r) { return parse_sweep_spec(r.spec_text, r.spec_path, "", r.spec_dir); }

SlurmRound plan_round(int round, const std::string& out_dir, const std::string& spec_path, const std::string& spec_text,
                      const std::string& exe, const SlurmOptions& opt, const std::vector<SweepPoint>& todo) {
  validate(opt);
  if (todo.empty()) fail("sweep --slurm: no points to submit");
  SlurmRound r;
  r.round = round;
  r.out_dir = abs_path(out_dir);
  r.spec_path = abs_path(spec_path);
  r.spec_dir = spec_folder(spec_path);
  r.spec_text = spec_text;
  r.cwd = fs::current_path().string();
  r.exe = exe;
  r.opt = opt;
  for (size_t i = 0; i < todo.size(); i += static_cast<size_t>(opt.points_per_task)) {
    std::vector<std::string> chunk;
    for (size_t k = i; k < std::min(todo.size(), i + static_cast<size_t>(opt.points_per_task)); ++k)
      chunk.push_back(todo[k].key());
    r.tasks.push_back(std::move(chunk));
  }
  return r;
}

std::string sbatch_script(const SlurmRound& r) {
  const SweepSpec spec = round_spec(r);
  check_sbatch_value(r.out_dir, "the output folder");
  check_sbatch_value(r.cwd, "the working folder");
  size_t points = 0;
  for (const auto& t : r.tasks) points += t.size();
  std::string job = "spikenerf-";
  for (char c : spec.name) job += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  std::string s = "#!/bin/bash\n";
  s += fmt::format("# spikenerf sweep '{}', round {}: {} points in {} array tasks ({} per task).\n", spec.name, r.round,
                   points, r.tasks.size(), r.opt.points_per_task);
  s += "# Written by `spikenerf sweep --slurm` (reports/src/slurm.hpp); submit it with sbatch. Task I runs\n";
  s += fmt::format("# the points of tasks[I] in {}.\n", round_plan_path(r.out_dir, r.round));
  s += fmt::format("#SBATCH --job-name={}-r{}\n", job, r.round);
  s += fmt::format("#SBATCH --array=0-{}{}\n", r.tasks.size() - 1,
                   r.opt.array_max > 0 ? fmt::format("%{}", r.opt.array_max) : "");
  s += "#SBATCH --ntasks=1\n";
  s += fmt::format("#SBATCH --cpus-per-task={}\n", r.opt.cpus_per_task);
  s += fmt::format("#SBATCH --output={}/slurm/logs/r{}-t%a.out\n", r.out_dir, r.round);
  s += fmt::format("#SBATCH --chdir={}\n", r.cwd);
  if (!r.opt.partition.empty()) s += fmt::format("#SBATCH --partition={}\n", r.opt.partition);
  if (!r.opt.time.empty()) s += fmt::format("#SBATCH --time={}\n", r.opt.time);
  for (const auto& a : r.opt.sbatch_args) s += fmt::format("#SBATCH {}\n", a);
  s += "set -eu\n";
  s += fmt::format("exec {} sweep --out {} --round {} --task \"$SLURM_ARRAY_TASK_ID\" --quiet\n", shell_quote(r.exe),
                   shell_quote(r.out_dir), r.round);
  return s;
}

std::string write_round(const SlurmRound& r) {
  make_dirs(r.out_dir + "/slurm/logs");
  make_dirs(r.out_dir + "/shards");
  const std::string script = round_script_path(r.out_dir, r.round);
  write_file_atomic(script, sbatch_script(r));
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  save_round(r);
  return script;
}

void submit_round(SlurmRound& r) {
  const std::string script = round_script_path(r.out_dir, r.round);
  std::string out;
  const int rc = run_capture({"sbatch", "--parsable", script}, out);
  if (rc == 127) fail("sweep --slurm: sbatch not found on PATH (is this a Slurm submit host?)");
  if (rc != 0) fail("sweep --slurm: sbatch {} failed (exit {}): {}", script, rc, last_words(out));
  std::string id = last_words(out);
  id = id.substr(0, id.find(';'));  // "JOBID;CLUSTER" on a federation
  if (id.empty() ||
      !std::all_of(id.begin(), id.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    fail("sweep --slurm: sbatch {} printed no job id: {}", script, last_words(out));
  r.job_id = id;
  save_round(r);
}

std::vector<SweepPoint> task_points(const SlurmRound& r, const SweepSpec& spec, int task) {
  const std::string plan = round_plan_path(r.out_dir, r.round);
  if (task < 0 || static_cast<size_t>(task) >= r.tasks.size())
    fail("sweep --task {}: {} has tasks 0..{}", task, plan, r.tasks.size() - 1);
  std::map<std::string, SweepPoint> by_key;
  for (const auto& p : expand(spec)) by_key.emplace(p.key(), p);
  std::vector<SweepPoint> pts;
  for (const auto& k : r.tasks[static_cast<size_t>(task)]) {
    const auto it = by_key.find(k);
    if (it == by_key.end()) fail("{}: task {} names point {}, which its spec does not have", plan, task, k);
    pts.push_back(it->second);
  }
  return pts;
}

// ---------------------------------------------------------------------------------------------
// Collect

Collected collect(const std::string& out_dir, const std::vector<SweepPoint>& points, bool write) {
  Collected c;
  c.points = points.size();
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < points.size(); ++i) index.emplace(points[i].key(), i);
  std::map<std::string, json> done;
  std::vector<json> foreign, foreign_failures;
  auto take = [&](const json& rec) {
    const std::string k = rec["key"].get<std::string>();
    if (!index.count(k)) return false;
    done.emplace(k, rec);  // the first record of a point wins
    return true;
  };
  for (const auto& rec : read_records(out_dir + "/results.jsonl", false))
    if (!take(rec)) foreign.push_back(rec);
  auto failure = [&](const json& rec) {
    const std::string k = rec["key"].get<std::string>();
    if (!index.count(k)) return false;
    c.failed[k] = rec.contains("error") && rec["error"].is_string() ? rec["error"].get<std::string>() : "failed";
    return true;
  };
  for (const auto& rec : read_records(out_dir + "/failures.jsonl", false))
    if (!failure(rec)) foreign_failures.push_back(rec);
  for (int rn : rounds(out_dir)) {
    const SlurmRound r = load_round(out_dir, rn);
    for (size_t t = 0; t < r.tasks.size(); ++t) {
      const std::string where = fmt::format("round {} task {}", rn, t);
      for (const auto& k : r.tasks[t]) c.where[k] = where;
      for (const auto& rec : read_records(shard_path(out_dir, rn, static_cast<int>(t)), false)) take(rec);
      for (const auto& rec : read_records(shard_failures_path(out_dir, rn, static_cast<int>(t)), false)) failure(rec);
    }
  }
  for (const auto& p : points) {
    const std::string k = p.key();
    if (done.count(k)) {
      c.failed.erase(k);
      c.records.push_back(done[k]);
    } else if (!c.failed.count(k)) {
      c.missing.push_back(k);
    }
  }
  if (write) {
    std::string res, fl;
    for (const auto& rec : c.records) res += rec.dump() + "\n";
    for (const auto& rec : foreign) res += rec.dump() + "\n";
    for (const auto& rec : foreign_failures) fl += rec.dump() + "\n";
    for (const auto& p : points)
      if (c.failed.count(p.key()))
        fl += json{{"key", p.key()}, {"point", p.to_json()}, {"error", c.failed[p.key()]}}.dump() + "\n";
    make_dirs(out_dir);
    write_file_atomic(out_dir + "/results.jsonl", res);
    if (!fl.empty() || fs::exists(out_dir + "/failures.jsonl")) write_file_atomic(out_dir + "/failures.jsonl", fl);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Queue state

QueueState queue_state(const std::vector<SlurmRound>& rs, bool ask_sacct) {
  QueueState q;
  std::set<std::string> ids;
  std::string id_list;
  for (const auto& r : rs)
    if (!r.job_id.empty() && ids.insert(r.job_id).second) id_list += (id_list.empty() ? "" : ",") + r.job_id;
  if (ids.empty()) return q;
  auto ours = [&](const std::string& task_id) {
    const size_t u = task_id.find('_');
    return u != std::string::npos && ids.count(task_id.substr(0, u)) &&
           std::all_of(task_id.begin() + static_cast<long>(u) + 1, task_id.end(),
                       [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); }) &&
           u + 1 < task_id.size();
  };
  // Every job of this user, one line per array task; filtered here (a -j list with a job that
  // has left the controller's memory makes squeue fail).
  std::string out;
  const int rc = run_capture({"squeue", "--me", "--noheader", "--array", "--format=%i|%T"}, out);
  if (rc == 0) {
    q.squeue_ok = true;
    for (const auto& l : split_lines(out)) {
      const size_t bar = l.find('|');
      if (bar == std::string::npos) continue;
      const std::string id = l.substr(0, bar);
      if (ours(id)) q.queued[id] = l.substr(bar + 1);
    }
  } else {
    q.notes.push_back(fmt::format("squeue failed (exit {}): {}", rc, last_words(out)));
  }
  if (ask_sacct) {
    const int rs2 = run_capture(
        {"sacct", "--noheader", "--parsable2", "--allocations", "--jobs=" + id_list, "--format=JobID,State,ExitCode"},
        out);
    if (rs2 == 0) {
      for (const auto& l : split_lines(out)) {
        std::vector<std::string> f;
        std::istringstream in(l);
        for (std::string x; std::getline(in, x, '|');) f.push_back(x);
        if (f.size() >= 2 && ours(f[0]) && !q.queued.count(f[0]))
          q.ended[f[0]] = f[1] + (f.size() >= 3 ? " exit " + f[2] : "");
      }
    } else {
      q.notes.push_back(fmt::format("sacct unavailable (exit {}): {}", rs2, last_words(out)));
    }
  }
  return q;
}

std::string status_text(const std::vector<SlurmRound>& rs, const Collected& c, const QueueState& q) {
  std::set<std::string> done;
  for (const auto& rec : c.records) done.insert(rec["key"].get<std::string>());
  std::string s = fmt::format("{} points: {} done, {} failed, {} missing\n", c.points, c.records.size(),
                              c.failed.size(), c.missing.size());
  bool lost = false;
  for (const auto& r : rs) {
    size_t pts = 0;
    for (const auto& t : r.tasks) pts += t.size();
    s += fmt::format("round {}: {}, {} task{}, {} point{}{}\n", r.round,
                     r.job_id.empty() ? "not submitted" : "job " + r.job_id, r.tasks.size(),
                     r.tasks.size() == 1 ? "" : "s", pts, pts == 1 ? "" : "s",
                     r.opt.partition.empty() ? "" : ", partition " + r.opt.partition);
    std::map<std::string, std::vector<int>> by_state;
    for (size_t t = 0; t < r.tasks.size(); ++t) {
      const std::string id = r.job_id + "_" + std::to_string(t);
      size_t d = 0, f = 0;
      for (const auto& k : r.tasks[t]) {
        d += done.count(k);
        f += c.failed.count(k);
      }
      std::string st;
      if (!r.job_id.empty() && q.queued.count(id))
        st = q.queued.at(id);
      else if (d == r.tasks[t].size())
        st = "done";
      else if (r.job_id.empty())
        st = "not submitted";
      else {
        st = f ? "ended with failed points" : "ended with points missing";
        if (q.ended.count(id)) st += " (" + q.ended.at(id) + ")";
        lost = true;
      }
      if (st != "done" && st != "not submitted" && d) st += fmt::format(", {}/{} points done", d, r.tasks[t].size());
      by_state[st].push_back(static_cast<int>(t));
    }
    for (const auto& [st, ts] : by_state)
      s += fmt::format("  {}: task{} {}\n", st, ts.size() == 1 ? "" : "s", ranges(ts));
  }
  for (const auto& [k, e] : c.failed)
    s += fmt::format("  failed {} ({}): {}\n", k, c.where.count(k) ? c.where.at(k) : "local", e);
  for (const auto& n : q.notes) s += "  note: " + n + "\n";
  if ((lost || !c.failed.empty()) && !rs.empty())
    s += "  to run the failed and missing points again: spikenerf sweep --resubmit " + rs.back().out_dir + "\n";
  return s;
}

}  // namespace spikenerf::reports
