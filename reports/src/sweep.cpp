#include "reports/src/sweep.hpp"

#include "sim/render/progress.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

namespace spikenerf::reports {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Spec

namespace {

template <typename T>
std::vector<T> list_of(const YAML::Node& n, const std::string& where) {
  std::vector<T> v;
  try {
    if (n.IsSequence()) {
      for (const auto& x : n) v.push_back(x.as<T>());
    } else if (n.IsScalar()) {
      v.push_back(n.as<T>());
    } else {
      fail("{}: expected a value or a list", where);
    }
  } catch (const YAML::Exception& e) {
    fail("{}: {}", where, e.what());
  }
  if (v.empty()) fail("{}: empty list", where);
  return v;
}

template <typename T>
T scalar(const YAML::Node& n, const std::string& where) {
  try {
    if (!n.IsScalar()) fail("{}: expected a single value", where);
    return n.as<T>();
  } catch (const YAML::Exception& e) {
    fail("{}: {}", where, e.what());
  }
}

std::string resolve(const std::string& p, const std::string& base) {
  if (p.empty() || base.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(base) / p).lexically_normal().string();
}

void check_member(const std::string& v, std::initializer_list<const char*> allowed, const std::string& where) {
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  fail("{}: '{}' is not one of {}", where, v, list);
}

}  // namespace

SweepSpec parse_sweep_spec(const std::string& text, const std::string& name, const std::string& cwd_base,
                           const std::string& spec_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("{}: not valid YAML: {}", name, e.what());
  }
  if (!root.IsMap()) fail("{}: expected a mapping at the top level", name);
  SweepSpec s;
  static const std::set<std::string> known = {"name",      "scenes",      "split",  "views",   "crop",
                                              "downscale", "T",           "t_temp", "coding",  "weight_bits",
                                              "vmem_bits", "arch",        "backend", "lambda", "occupancy",
                                              "early_stop", "seed",       "compare_golden", "jobs",
                                              "ets",       "packet_rays", "paths_relative_to"};
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (!known.count(k)) fail("{}: unknown key '{}'", name, k);
  }
  const auto key = [&](const char* k) { return name + ": " + k; };
  if (root["paths_relative_to"]) s.paths_relative_to = scalar<std::string>(root["paths_relative_to"], key("paths_relative_to"));
  check_member(s.paths_relative_to, {"cwd", "spec"}, key("paths_relative_to"));
  if (s.paths_relative_to == "spec" && spec_dir.empty())
    fail("{}: paths relative to the spec need the spec's folder (this spec has no file)", key("paths_relative_to"));
  const std::string base_dir = s.paths_relative_to == "spec" ? spec_dir : cwd_base;
  s.name = root["name"] ? scalar<std::string>(root["name"], key("name")) : fs::path(name).stem().string();
  if (!root["scenes"] || !root["scenes"].IsSequence() || root["scenes"].size() == 0)
    fail("{}: 'scenes' must be a non-empty list of {{name, data, ann}}", name);
  for (size_t i = 0; i < root["scenes"].size(); ++i) {
    const YAML::Node n = root["scenes"][i];
    const std::string w = fmt::format("{}: scenes[{}]", name, i);
    if (!n.IsMap()) fail("{}: expected {{name, data, ann}}", w);
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (k != "name" && k != "data" && k != "ann") fail("{}: unknown key '{}'", w, k);
    }
    if (!n["name"] || !n["data"] || !n["ann"]) fail("{}: needs name, data and ann", w);
    s.scenes.push_back({scalar<std::string>(n["name"], w + ".name"), resolve(scalar<std::string>(n["data"], w + ".data"), base_dir),
                        resolve(scalar<std::string>(n["ann"], w + ".ann"), base_dir)});
  }
  if (root["split"]) s.split = scalar<std::string>(root["split"], key("split"));
  check_member(s.split, {"train", "val", "test"}, key("split"));
  if (root["views"]) s.views = scalar<std::string>(root["views"], key("views"));
  if (root["crop"]) s.crop = scalar<std::string>(root["crop"], key("crop"));
  if (root["downscale"]) s.downscale = scalar<int>(root["downscale"], key("downscale"));
  if (s.downscale < 1) fail("{}: must be >= 1", key("downscale"));
  if (root["T"]) s.T = list_of<int>(root["T"], key("T"));
  if (root["t_temp"]) s.t_temp = list_of<int>(root["t_temp"], key("t_temp"));
  if (root["coding"]) s.coding = list_of<std::string>(root["coding"], key("coding"));
  if (root["weight_bits"]) s.weight_bits = list_of<int>(root["weight_bits"], key("weight_bits"));
  if (root["vmem_bits"]) s.vmem_bits = list_of<int>(root["vmem_bits"], key("vmem_bits"));
  if (root["arch"]) s.arch = list_of<std::string>(root["arch"], key("arch"));
  if (root["backend"]) s.backend = list_of<std::string>(root["backend"], key("backend"));
  if (root["lambda"]) s.lambda = scalar<std::string>(root["lambda"], key("lambda"));
  if (root["occupancy"]) s.occupancy = scalar<std::string>(root["occupancy"], key("occupancy"));
  if (root["early_stop"]) s.early_stop = scalar<std::string>(root["early_stop"], key("early_stop"));
  if (root["ets"]) s.ets = scalar<std::string>(root["ets"], key("ets"));
  if (root["packet_rays"]) s.packet_rays = scalar<int>(root["packet_rays"], key("packet_rays"));
  if (root["seed"]) s.seed = scalar<uint32_t>(root["seed"], key("seed"));
  if (root["compare_golden"]) s.compare_golden = scalar<bool>(root["compare_golden"], key("compare_golden"));
  if (root["jobs"]) s.jobs = scalar<int>(root["jobs"], key("jobs"));
  for (int t : s.T)
    if (t < 1 || t > 8191) fail("{}: {} is outside 1..8191", key("T"), t);
  for (int t : s.t_temp)
    if (t < 0 || t > 8191) fail("{}: {} is outside 0..8191 (0 means T)", key("t_temp"), t);
  for (const auto& c : s.coding) check_member(c, {"poisson", "deterministic"}, key("coding"));
  for (const auto& b : s.backend) check_member(b, {"ann", "reference", "golden", "systemc", "rtl"}, key("backend"));
  for (int b : s.weight_bits)
    if (b < 2 || b > 16) fail("{}: {} is outside 2..16", key("weight_bits"), b);
  for (int b : s.vmem_bits)
    if (b < 8 || b > 32) fail("{}: {} is outside 8..32", key("vmem_bits"), b);
  check_member(s.occupancy, {"on", "off", "auto"}, key("occupancy"));
  check_member(s.early_stop, {"on", "off"}, key("early_stop"));
  check_member(s.ets, {"epsilon", "tau"}, key("ets"));
  if (s.packet_rays < 0 || s.packet_rays > 65536) fail("{}: {} is outside 0..65536", key("packet_rays"), s.packet_rays);
  check_member(s.lambda, {"max", "p99.9", "p99.99", "tcl"}, key("lambda"));
  if (s.jobs < 0) fail("{}: must be >= 0", key("jobs"));
  return s;
}

SweepSpec load_sweep_spec(const std::string& path) {
  return parse_sweep_spec(read_file(path), path, "", spec_folder(path));
}

std::string spec_folder(const std::string& spec_path) {
  return fs::absolute(spec_path).lexically_normal().parent_path().string();
}

std::string SweepPoint::key() const {
  return fmt::format("{}|{}|T{}|tt{}|{}|w{}|v{}|{}", scene, backend, T, t_temp, coding, weight_bits, vmem_bits, arch);
}

json SweepPoint::to_json() const {
  json j{{"scene", scene}, {"backend", backend}};
  j["T"] = T ? json(T) : json(nullptr);
  j["t_temp"] = t_temp ? json(t_temp) : json(nullptr);
  j["coding"] = coding.empty() ? json(nullptr) : json(coding);
  j["weight_bits"] = weight_bits ? json(weight_bits) : json(nullptr);
  j["vmem_bits"] = vmem_bits ? json(vmem_bits) : json(nullptr);
  j["arch"] = arch.empty() ? json(nullptr) : json(arch);
  return j;
}

std::vector<SweepPoint> expand(const SweepSpec& s) {
  std::vector<SweepPoint> out;
  std::set<std::string> seen;
  for (const auto& sc : s.scenes)
    for (int T : s.T)
      for (int tt0 : s.t_temp)
        for (const auto& coding : s.coding)
          for (int wb : s.weight_bits)
            for (int vb : s.vmem_bits)
              for (const auto& arch : s.arch)
                for (const auto& be : s.backend) {
                  const int tt = tt0 == 0 ? T : tt0;
                  if (tt > T) continue;  // T_temp beyond T is not a point
                  SweepPoint p;
                  p.scene = sc.name;
                  p.backend = be;
                  if (be != "ann") {
                    p.T = T;
                    p.t_temp = tt;
                    p.coding = coding;
                  }
                  if (be != "ann" && be != "reference") {
                    p.weight_bits = wb;
                    p.vmem_bits = vb;
                    p.arch = arch;
                  }
                  if (seen.insert(p.key()).second) out.push_back(p);
                }
  return out;
}

json deterministic_record(const json& rec, const std::string& out_dir) {
  static const std::set<std::string> timing = {"wall_s", "backend_s", "golden_s", "sim_samples_per_s"};
  const std::string prefix = out_dir + "/";
  if (rec.is_object()) {
    json o = json::object();
    for (const auto& [k, v] : rec.items())
      if (!timing.count(k)) o[k] = deterministic_record(v, out_dir);
    return o;
  }
  if (rec.is_array()) {
    json a = json::array();
    for (const auto& v : rec) a.push_back(deterministic_record(v, out_dir));
    return a;
  }
  if (rec.is_string()) {
    std::string t = rec.get<std::string>();
    for (size_t p = t.find(prefix); p != std::string::npos; p = t.find(prefix, p + 6)) t.replace(p, prefix.size(), "<OUT>/");
    return t;
  }
  return rec;
}

namespace {
size_t leaves(const json& j) {
  if (!j.is_structured() || j.empty()) return 1;
  size_t n = 0;
  for (const auto& v : j) n += leaves(v);
  return n;
}
}  // namespace

Comparison compare_results(const std::string& dir_a, const std::string& dir_b) {
  auto load = [](const std::string& d) {
    std::map<std::string, json> m;
    for (const auto& rec : read_records(d + "/results.jsonl", false))
      m.emplace(rec["key"].get<std::string>(), deterministic_record(rec, d));
    return m;
  };
  const auto a = load(dir_a), b = load(dir_b);
  Comparison c;
  for (const auto& [k, ra] : a) {
    const auto it = b.find(k);
    if (it == b.end()) {
      c.only_a.push_back(k);
      continue;
    }
    ++c.points;
    c.values += leaves(ra);
    if (ra == it->second) continue;
    std::set<std::string> names;
    for (const auto& [n, v] : ra.items()) names.insert(n);
    for (const auto& [n, v] : it->second.items()) names.insert(n);
    for (const auto& n : names)
      if (!ra.contains(n) || !it->second.contains(n) || ra[n] != it->second[n]) c.differ[k].push_back(n);
  }
  for (const auto& [k, rb] : b)
    if (!a.count(k)) c.only_b.push_back(k);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Results file

std::vector<json> read_records(const std::string& path, bool repair) {
  std::vector<json> recs;
  if (!fs::exists(path)) return recs;
  std::string text = read_file(path);
  const size_t last_nl = text.rfind('\n');
  const size_t keep = last_nl == std::string::npos ? 0 : last_nl + 1;
  if (keep != text.size()) {
    // A write cut short by a kill: the tail has no newline. Drop it; the point runs again.
    if (repair && ::truncate(path.c_str(), static_cast<off_t>(keep)) != 0)
      fail("{}: cannot cut the torn last line: {}", path, std::strerror(errno));
    text.resize(keep);
  }
  size_t b = 0, line = 0;
  while (b < text.size()) {
    const size_t e = text.find('\n', b);
    ++line;
    const std::string l = text.substr(b, e - b);
    b = e + 1;
    json j;
    try {
      j = json::parse(l);
    } catch (const json::exception& ex) {
      fail("{}: line {} is not valid JSON ({}); remove it to continue", path, line, ex.what());
    }
    if (!j.is_object() || !j.contains("key") || !j["key"].is_string()) fail("{}: line {} has no \"key\"", path, line);
    recs.push_back(std::move(j));
  }
  return recs;
}

std::set<std::string> repair_and_read_keys(const std::string& path) {
  std::set<std::string> keys;
  size_t line = 0;
  for (const auto& j : read_records(path, true)) {
    ++line;
    if (!keys.insert(j["key"].get<std::string>()).second)
      fail("{}: line {} repeats point {}", path, line, j["key"].get<std::string>());
  }
  return keys;
}

void append_line(const std::string& path, const std::string& line) {
  if (line.find('\n') != std::string::npos) fail("{}: a result line may not contain a newline", path);
  const std::string buf = line + "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) fail("{}: cannot open for appending: {}", path, std::strerror(errno));
  const ssize_t w = ::write(fd, buf.data(), buf.size());
  const int err = errno;
  const bool synced = w == static_cast<ssize_t>(buf.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (w != static_cast<ssize_t>(buf.size()))
    fail("{}: short append ({} of {} bytes): {}", path, w, buf.size(), std::strerror(err));
  if (!synced) fail("{}: fsync failed: {}", path, std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// Running

SweepStats run_sweep(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& out_dir,
                     const PointRunner& run, bool progress) {
  make_dirs(out_dir);
  return run_points(spec, points, out_dir + "/results.jsonl", out_dir + "/failures.jsonl", run, progress);
}

SweepStats run_points(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::string& results,
                      const std::string& failures, const PointRunner& run, bool progress) {
  const std::set<std::string> done = repair_and_read_keys(results);
  SweepStats st;
  st.points = points.size();
  std::vector<const SweepPoint*> todo;
  for (const auto& p : points) {
    if (done.count(p.key()))
      ++st.skipped;
    else
      todo.push_back(&p);
  }
  unsigned jobs = spec.jobs > 0 ? static_cast<unsigned>(spec.jobs) : std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min<unsigned>(jobs, static_cast<unsigned>(std::max<size_t>(todo.size(), 1)));
  render::Progress bar("sweep " + spec.name, todo.size(), "points", progress);
  std::atomic<size_t> next{0}, ran{0}, failed{0};
  std::mutex mu;
  auto worker = [&] {
    for (size_t i; (i = next++) < todo.size();) {
      const SweepPoint& p = *todo[i];
      try {
        json rec = run(p);
        rec["key"] = p.key();
        rec["point"] = p.to_json();
        rec["sweep"] = spec.name;
        std::lock_guard<std::mutex> lk(mu);
        append_line(results, rec.dump());
        ++ran;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lk(mu);
        append_line(failures, json{{"key", p.key()}, {"point", p.to_json()}, {"error", e.what()}}.dump());
        ++failed;
      }
      bar.add(1);
    }
  };
  std::vector<std::thread> th;
  for (unsigned t = 0; t < jobs; ++t) th.emplace_back(worker);
  for (auto& t : th) t.join();
  bar.finish();
  st.ran = ran;
  st.failed = failed;
  return st;
}

namespace {

// Forks, sends the child's stdout and stderr to `out` (appended), execs argv, waits.
int spawn_wait(const std::vector<std::string>& argv, const std::string& out) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) fail("cannot fork for {}: {}", argv[0], std::strerror(errno));
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execvp(args[0], args.data());  // a bare name (sbatch) is looked up on PATH
    _exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) fail("waitpid for {}: {}", argv[0], std::strerror(errno));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

int run_process(const std::vector<std::string>& argv, const std::string& log) {
  {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    std::ofstream(log, std::ios::app) << "$ " << cmd << "\n";
  }
  return spawn_wait(argv, log);
}

int run_capture(const std::vector<std::string>& argv, std::string& output) {
  char tmpl[] = "/tmp/spikenerf_cmd_XXXXXX";
  const int fd = ::mkstemp(tmpl);
  if (fd < 0) fail("cannot create a temporary file for {}: {}", argv[0], std::strerror(errno));
  ::close(fd);
  int rc = 127;
  try {
    rc = spawn_wait(argv, tmpl);
    output = read_file(tmpl);
  } catch (...) {
    ::unlink(tmpl);
    throw;
  }
  ::unlink(tmpl);
  return rc;
}

namespace {

std::string safe_name(const std::string& key) {
  std::string s = key;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s;
}

std::string last_line(const std::string& log) {
  std::ifstream f(log);
  std::string l, last;
  while (std::getline(f, l))
    if (!l.empty() && l.find('\r') == std::string::npos) last = l;
  return last;
}

// Builds each shared artifact (SNN, program) once, whichever worker asks first.
class Artifacts {
 public:
  void make(const std::string& path, const std::function<void()>& build) {
    std::shared_ptr<std::mutex> m;
    {
      std::lock_guard<std::mutex> lk(mu_);
      auto& p = locks_[path];
      if (!p) p = std::make_shared<std::mutex>();
      m = p;
    }
    std::lock_guard<std::mutex> lk(*m);
    if (fs::exists(path)) return;  // the tools write atomically: present means complete
    build();
  }

 private:
  std::mutex mu_;
  std::map<std::string, std::shared_ptr<std::mutex>> locks_;
};

}  // namespace

std::string this_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec || p.empty()) fail("sweep: cannot find the spikenerf binary (/proc/self/exe): {}", ec.message());
  return p.string();
}

PointRunner process_runner(const SweepSpec& spec, const std::string& exe, const std::string& out_dir) {
  auto art = std::make_shared<Artifacts>();
  const std::string work = out_dir + "/work";
  make_dirs(work + "/logs");
  make_dirs(work + "/points");
  return [spec, exe, work, art](const SweepPoint& p) -> json {
    const auto sc = std::find_if(spec.scenes.begin(), spec.scenes.end(), [&](const SweepScene& s) { return s.name == p.scene; });
    if (sc == spec.scenes.end()) fail("sweep: point {} names an unknown scene", p.key());
    const std::string sdir = work + "/" + safe_name(sc->name);
    make_dirs(sdir);
    auto check = [&](const std::vector<std::string>& argv, const std::string& log, const std::string& what) {
      const int rc = run_process(argv, log);
      if (rc != 0) fail("{} failed (exit {}): {} [log {}]", what, rc, last_line(log), log);
    };
    const std::string snn = sdir + "/snn.safetensors";
    if (p.backend != "ann")
      art->make(snn, [&] {
        check({exe, "convert", "--model", sc->ann, "--data", sc->data, "--out", snn, "--lambda", spec.lambda, "--downscale",
               std::to_string(spec.downscale), "--seed", std::to_string(spec.seed)},
              sdir + "/convert.log", "convert " + sc->name);
      });
    std::string prog;
    if (!p.arch.empty()) {
      prog = fmt::format("{}/prog_T{}_tt{}_w{}_v{}_{}.snp", sdir, p.T, p.t_temp, p.weight_bits, p.vmem_bits,
                         safe_name(fs::path(p.arch).stem().string()));
      art->make(prog, [&] {
        check({exe, "compile", "--snn", snn, "--arch", p.arch, "--out", prog, "--T", std::to_string(p.T), "--t-temp",
               std::to_string(p.t_temp), "--weight-bits", std::to_string(p.weight_bits), "--vmem-bits",
               std::to_string(p.vmem_bits)},
              prog + ".log", "compile " + fs::path(prog).filename().string());
      });
    }
    const std::string name = safe_name(p.key());
    const std::string report = work + "/points/" + name + ".json";
    const std::string log = work + "/logs/" + name + ".log";
    std::vector<std::string> a{exe,          "render",      "--backend", p.backend, "--data",   sc->data, "--split",
                               spec.split,   "--downscale", std::to_string(spec.downscale), "--report", report,
                               "--quiet",    "--no-images", "--threads", "1",       "--occupancy", spec.occupancy,
                               "--early-stop", spec.early_stop};
    if (!spec.views.empty()) a.insert(a.end(), {"--views", spec.views});
    if (!spec.crop.empty()) a.insert(a.end(), {"--crop", spec.crop});
    if (spec.packet_rays > 0) a.insert(a.end(), {"--packet-rays", std::to_string(spec.packet_rays)});
    if (p.backend == "ann") {
      a.insert(a.end(), {"--model", sc->ann});
    } else {
      a.insert(a.end(), {"--ann", sc->ann, "--coding", p.coding, "--seed", std::to_string(spec.seed)});
      if (p.backend == "reference")
        a.insert(a.end(), {"--model", snn, "--T", std::to_string(p.T), "--t-temp", std::to_string(p.t_temp), "--ets", spec.ets});
      else
        a.insert(a.end(), {"--program", prog, "--arch", p.arch});
      if (spec.compare_golden && (p.backend == "systemc" || p.backend == "rtl")) a.push_back("--compare-golden");
    }
    fs::remove(report);
    check(a, log, "render " + p.key());
    json j;
    try {
      j = json::parse(read_file(report));
    } catch (const json::exception& e) {
      fail("{}: not valid JSON: {}", report, e.what());
    }
    return j;
  };
}

}  // namespace spikenerf::reports
