#pragma once
// `spikenerf sweep`: the Cartesian product of scene × T × T_temp × coding × bit widths × arch ×
// backend (reports/sweeps/*.yaml), every point a `spikenerf render` run in its own process,
// all cores busy. Results are one JSON line per point in DIR/results.jsonl. The file is the
// resume state: a point whose key has a line is finished and skipped; a line is appended with
// one O_APPEND write under a lock and fsync'ed, and a torn last line (a kill during the write)
// is cut off on the next start, so the file never holds a corrupt or duplicate line.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace spikenerf::reports {

struct SweepScene {
  std::string name;
  std::string data;  // dataset folder
  std::string ann;   // the trained ANN model
};

struct SweepSpec {
  std::string name;
  std::vector<SweepScene> scenes;
  std::string split = "test", views = "0", crop;
  int downscale = 1;
  std::vector<int> T{256};
  std::vector<int> t_temp{0};  // 0: T_temp = T (no ETS)
  std::vector<std::string> coding{"poisson"};
  std::vector<int> weight_bits{16}, vmem_bits{32};
  std::vector<std::string> arch{"default"};
  std::vector<std::string> backend{"golden"};
  std::string lambda = "max";
  std::string occupancy = "auto", early_stop = "off";
  std::string ets = "epsilon";  // reference points: epsilon (paper) or tau (the programs' hardware form)
  int packet_rays = 0;          // rays per packet; 0 = render's default
  uint32_t seed = 0;
  bool compare_golden = false;  // systemc/rtl points also run golden
  int jobs = 0;                 // parallel points; 0 = every core
  std::string paths_relative_to = "cwd";  // scene paths: relative to the cwd, or to the spec's folder ("spec")
};

// Parses and validates; unknown keys and bad values fail with the key path. Relative scene paths
// are resolved against `cwd_base` ("" = left relative to the cwd), or, when the spec says
// `paths_relative_to: spec`, against `spec_dir` (the spec file's absolute folder).
SweepSpec parse_sweep_spec(const std::string& yaml_text, const std::string& name, const std::string& cwd_base,
                           const std::string& spec_dir = "");
SweepSpec load_sweep_spec(const std::string& path);
std::string spec_folder(const std::string& spec_path);  // absolute, normalised

// One design point. Parameters a backend ignores are normalised away (ann: no T/coding/bits/
// arch; reference: no bits/arch), so the product never runs the same render twice.
struct SweepPoint {
  std::string scene, backend, coding, arch;
  int T = 0, t_temp = 0, weight_bits = 0, vmem_bits = 0;
  std::string key() const;  // stable, unique per distinct point
  nlohmann::json to_json() const;
};
std::vector<SweepPoint> expand(const SweepSpec& s);

// A record as two runs of the same point must agree on it: without the wall-clock keys
// (wall_s, backend_s, golden_s, sim_samples_per_s, at any depth) and with `out_dir` + "/" in
// strings (the program's path) written as "<OUT>/".
nlohmann::json deterministic_record(const nlohmann::json& rec, const std::string& out_dir);

// DIR_A/results.jsonl against DIR_B/results.jsonl, point by point on deterministic_record().
struct Comparison {
  size_t points = 0, values = 0;                            // points in both; leaf values compared
  std::vector<std::string> only_a, only_b;                  // keys in one file only
  std::map<std::string, std::vector<std::string>> differ;   // key -> top-level keys that differ
  bool same() const { return only_a.empty() && only_b.empty() && differ.empty(); }
};
Comparison compare_results(const std::string& dir_a, const std::string& dir_b);

// Results file handling (exposed for tests).
// Cuts a torn last line, checks every other line parses; returns the keys present. Fails on a
// corrupt line that is not the last, or a duplicate key.
std::set<std::string> repair_and_read_keys(const std::string& results_path);
// Every complete line of a results file (each an object with "key"), in file order; a torn last
// line is ignored, and with `repair` also cut off the file. Fails on a corrupt earlier line.
std::vector<nlohmann::json> read_records(const std::string& path, bool repair);
// Appends `line` + '\n' with one write(2) on an O_APPEND descriptor, then fsync.
void append_line(const std::string& path, const std::string& line);

// Runs one point and returns its record (the render report plus "point" and "key"); throws on
// failure. The default runs the `spikenerf` binary.
using PointRunner = std::function<nlohmann::json(const SweepPoint&)>;

struct SweepStats {
  size_t points = 0, skipped = 0, ran = 0, failed = 0;
};
// Runs every point not yet in DIR/results.jsonl with `jobs` workers (spec.jobs, 0 = cores).
SweepStats run_sweep(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& out_dir,
                     const PointRunner& run, bool progress = true);
// The same with explicit results and failures files (a Slurm task's shard: reports/src/slurm.hpp).
SweepStats run_points(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& results_path,
                      const std::string& failures_path, const PointRunner& run, bool progress = true);

// The running binary's absolute path (/proc/self/exe): the `exe` of process_runner().
std::string this_executable();

// The runner that executes the `spikenerf` binary `exe`: convert (once per scene), compile
// (once per program), render, with logs in DIR/work/logs.
PointRunner process_runner(const SweepSpec& spec, const std::string& exe, const std::string& out_dir);

// Runs argv (argv[0] is the program path, or a name looked up on PATH) with stdout and stderr appended to `log`; returns the
// exit status (128 + signal when killed).
int run_process(const std::vector<std::string>& argv, const std::string& log);
// The same with stdout and stderr returned in `output` (for sbatch, squeue, sacct).
int run_capture(const std::vector<std::string>& argv, std::string& output);

}  // namespace spikenerf::reports
