#pragma once
// `spikenerf sweep --slurm`: the same sweep (reports/src/sweep.hpp) as a Slurm array job. The
// output folder is the only shared state:
//
//   DIR/slurm/round-R.json     the plan of submission R: the spec's text and folder, the cwd,
//                              the binary, the Slurm options, the point keys of every array task
//                              and (once submitted) the job id
//   DIR/slurm/round-R.sbatch   the array script: task I runs `spikenerf sweep --out DIR
//                              --round R --task I`, i.e. run_points() on its chunk with the same
//                              process_runner() a local sweep uses
//   DIR/slurm/logs/rR-tI.out   the task's stdout and stderr
//   DIR/shards/rR-tI.jsonl     the task's result lines (append_line: one write, fsync'ed, so a
//                              task killed mid-point leaves the point absent, never half a line)
//   DIR/shards/rR-tI.failures.jsonl
//
// `--collect DIR` merges DIR/results.jsonl and every shard into DIR/results.jsonl (atomically,
// in point order) and names the failed and the missing points; `--resubmit DIR` submits those
// as round R+1; `--status DIR` joins squeue/sacct with the shards.
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "reports/src/sweep.hpp"

namespace spikenerf::reports {

struct SlurmOptions {
  std::string partition;                 // empty: the cluster's default partition
  std::string time;                      // per task wall limit (sbatch --time); empty: the partition's
  int array_max = 0;                     // at most this many tasks at once (--array=0-N%K); 0: no limit
  int points_per_task = 1;               // consecutive points per array task
  int cpus_per_task = 1;                 // workers per task (the task's --jobs)
  std::vector<std::string> sbatch_args;  // extra `#SBATCH` lines (--account=..., --qos=...)
};
nlohmann::json to_json(const SlurmOptions& o);
SlurmOptions slurm_options_from_json(const nlohmann::json& j, const std::string& where);
// Checks the values; fails naming the flag.
void validate(const SlurmOptions& o);

struct SlurmRound {
  int round = 0;
  std::string out_dir;                         // absolute
  std::string spec_path, spec_dir, spec_text;  // the spec as submitted (spec_dir absolute)
  std::string cwd;                             // the tasks run here (sbatch --chdir)
  std::string exe;                             // the spikenerf binary the tasks run
  SlurmOptions opt;
  std::vector<std::vector<std::string>> tasks;  // point keys per array task
  std::string job_id;                           // empty until submitted
};

std::string round_plan_path(const std::string& out_dir, int round);
std::string round_script_path(const std::string& out_dir, int round);
std::string shard_path(const std::string& out_dir, int round, int task);
std::string shard_failures_path(const std::string& out_dir, int round, int task);

// Rounds present in DIR/slurm, ascending (empty: never submitted).
std::vector<int> rounds(const std::string& out_dir);
SlurmRound load_round(const std::string& out_dir, int round);
void save_round(const SlurmRound& r);
// The spec of a round, parsed from its stored text exactly as `load_sweep_spec` parses the file.
SweepSpec round_spec(const SlurmRound& r);

// A new round over `todo` (in the order given), chunked by opt.points_per_task; nothing written.
SlurmRound plan_round(int round, const std::string& out_dir, const std::string& spec_path, const std::string& spec_text,
                      const std::string& exe, const SlurmOptions& opt, const std::vector<SweepPoint>& todo);
std::string sbatch_script(const SlurmRound& r);
// Writes the plan and the script (atomically); returns the script's path.
std::string write_round(const SlurmRound& r);
// `sbatch --parsable SCRIPT`; stores the job id in the plan. Fails with sbatch's message.
void submit_round(SlurmRound& r);

// The points of task `task` of a round, checked against the round's spec.
std::vector<SweepPoint> task_points(const SlurmRound& r, const SweepSpec& spec, int task);

struct Collected {
  size_t points = 0;
  std::vector<nlohmann::json> records;        // finished points of the sweep, point order
  std::map<std::string, std::string> failed;  // key -> last error, not finished since
  std::vector<std::string> missing;           // neither finished nor failed, point order
  std::map<std::string, std::string> where;   // key -> "round R task I" (its latest task)
};
// Reads DIR/results.jsonl, DIR/failures.jsonl and every shard (read only; a torn last line of a
// shard still being written is ignored). With `write`, rewrites DIR/results.jsonl (this sweep's
// records in point order, then lines of other sweeps sharing the folder, untouched) and
// DIR/failures.jsonl (the points still failing, plus other sweeps' lines), each atomically.
Collected collect(const std::string& out_dir, const std::vector<SweepPoint>& points, bool write);

// Slurm's view of the rounds' array tasks: "JOB_TASK" -> state (squeue, then sacct for tasks
// that left the queue). `note` gets what could not be asked (e.g. sacct without accounting).
struct QueueState {
  std::map<std::string, std::string> queued;  // in squeue: PENDING, RUNNING, COMPLETING, ...
  std::map<std::string, std::string> ended;   // from sacct: COMPLETED, CANCELLED, FAILED, ...
  std::vector<std::string> notes;
  bool squeue_ok = false;
};
QueueState queue_state(const std::vector<SlurmRound>& rs, bool ask_sacct);

// The `--status` text: points done/failed/missing, and per round its tasks by state.
std::string status_text(const std::vector<SlurmRound>& rs, const Collected& c, const QueueState& q);

}  // namespace spikenerf::reports
