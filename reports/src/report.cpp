#include "reports/src/report.hpp"

#include "reports/src/sweep.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace spikenerf::reports {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kPaperBestRatio = 2.27;  // the paper's best energy ratio (abstract, Table 3)
constexpr double kLossBudgetDb = 0.3;
constexpr double kIcarusNjPerSample = 105;  // ICARUS (Rao et al., ACM TOG 2022), 40 nm: energy per sample
const std::set<std::string> kSnn = {"reference", "golden", "systemc", "rtl"};

const json* at_path(const json& j, const std::string& path) {
  const json* cur = &j;
  size_t b = 0;
  while (b <= path.size()) {
    const size_t e = std::min(path.find('.', b), path.size());
    const std::string k = path.substr(b, e - b);
    if (!cur->is_object() || !cur->contains(k)) return nullptr;
    cur = &(*cur)[k];
    b = e + 1;
  }
  return cur->is_null() ? nullptr : cur;
}
std::optional<double> num(const json& j, const std::string& path) {
  const json* v = at_path(j, path);
  if (v && v->is_number()) return v->get<double>();
  if (v && v->is_object() && v->contains("total") && (*v)["total"].is_number()) return (*v)["total"].get<double>();
  return std::nullopt;
}
std::string str(const json& j, const std::string& path) {
  const json* v = at_path(j, path);
  if (!v) return "";
  return v->is_string() ? v->get<std::string>() : v->dump();
}

std::string fmt_num(std::optional<double> v, const char* f = "{:.3f}") {
  if (!v) return "–";
  return fmt::format(fmt::runtime(f), *v);
}
std::string fmt_sci(std::optional<double> v) { return v ? fmt::format("{:.3g}", *v) : "–"; }

// The sweep's scene name (a spec may render one dataset as two scenes with different options),
// else the render report's dataset name.
std::string scene_of(const json& r) {
  const std::string s = str(r, "point.scene");
  return s.empty() ? str(r, "scene") : s;
}

// The ANN's PSNR for a record: its own baseline, else the scene's ann record.
std::optional<double> ann_psnr(const json& r, const std::map<std::string, double>& ann_by_scene) {
  if (auto v = num(r, "ann.psnr_db")) return v;
  auto it = ann_by_scene.find(scene_of(r));
  if (it != ann_by_scene.end()) return it->second;
  return std::nullopt;
}

std::string bits(const json& r) {
  const std::string w = str(r, "point.weight_bits"), v = str(r, "point.vmem_bits");
  return w.empty() ? "–" : w + "/" + v;
}
std::string arch_name(const json& r) {
  std::string a = str(r, "point.arch");
  if (a.empty()) a = str(r, "arch");
  return a.empty() ? "–" : fs::path(a).stem().string();
}
std::string point_label(const json& r) {
  return fmt::format("{} {} T={} T_temp={} {} w/v={} {}", scene_of(r), str(r, "backend"), str(r, "T"), str(r, "t_temp"),
                     str(r, "coding"), bits(r), arch_name(r));
}

// Which dataflow-model points keep iso-area with the ANN partner (the run area with buffers and
// lane register files within 2%): the best point's and the event point's verdicts, and how many
// time_batched points do.
std::string iso_area_cell(const json& r) {
  const json* pts = at_path(r, "dataflow_model.time_batched");
  size_t in = 0, n = 0;
  if (pts && pts->is_array())
    for (const auto& p : *pts) n++, in += p.value("iso_area", false) ? 1 : 0;
  auto yn = [&](const char* k) {
    const json* v = at_path(r, k);
    return v && v->is_boolean() ? (v->get<bool>() ? "yes" : "no") : "–";
  };
  return fmt::format("{} / {} / {} of {}", yn("dataflow_model.best.iso_area"), yn("dataflow_model.event.iso_area"), in, n);
}
// The design point without the backend: what the ladder compares across simulators.
std::string design_key(const json& r) {
  return fmt::format("{}|T{}|tt{}|{}|{}|{}|{}|{}", scene_of(r), str(r, "T"), str(r, "t_temp"), str(r, "coding"), bits(r),
                     arch_name(r), str(r, "views"), str(r, "crop"));
}

// A document rendered to Markdown and HTML with the same content.
class Doc {
 public:
  void heading(int level, const std::string& t) {
    md_ += std::string(static_cast<size_t>(level), '#') + " " + t + "\n\n";
    html_ += fmt::format("<h{0}>{1}</h{0}>\n", level, esc(t));
  }
  void para(const std::string& t) {
    md_ += t + "\n\n";
    html_ += "<p>" + esc(t) + "</p>\n";
  }
  void bullets(const std::vector<std::string>& items) {
    html_ += "<ul>\n";
    for (const auto& i : items) {
      md_ += "- " + i + "\n";
      html_ += "<li>" + esc(i) + "</li>\n";
    }
    md_ += "\n";
    html_ += "</ul>\n";
  }
  void table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows) {
    if (rows.empty()) {
      para("(no data)");
      return;
    }
    md_ += "|";
    html_ += "<table>\n<tr>";
    for (const auto& h : head) {
      md_ += " " + h + " |";
      html_ += "<th>" + esc(h) + "</th>";
    }
    md_ += "\n|";
    html_ += "</tr>\n";
    for (size_t i = 0; i < head.size(); ++i) md_ += "---|";
    md_ += "\n";
    for (const auto& r : rows) {
      md_ += "|";
      html_ += "<tr>";
      for (const auto& c : r) {
        md_ += " " + c + " |";
        html_ += "<td>" + esc(c) + "</td>";
      }
      md_ += "\n";
      html_ += "</tr>\n";
    }
    md_ += "\n";
    html_ += "</table>\n";
  }
  void image(const std::string& rel, const std::string& alt) {
    md_ += "![" + alt + "](" + rel + ")\n\n";
    html_ += "<p><img src=\"" + esc(rel) + "\" alt=\"" + esc(alt) + "\"></p>\n";
  }
  std::string markdown() const { return md_; }
  std::string html(const std::string& title) const {
    return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + esc(title) +
           "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto}table{border-collapse:collapse;"
           "font-size:12px}td,th{border:1px solid #bbb;padding:2px 6px}img{max-width:100%}</style></head><body>\n" +
           html_ + "</body></html>\n";
  }

 private:
  static std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
      if (c == '<') o += "&lt;";
      else if (c == '>') o += "&gt;";
      else if (c == '&') o += "&amp;";
      else if (c == '"') o += "&quot;";
      else o += c;
    }
    return o;
  }
  std::string md_, html_;
};

}  // namespace

std::vector<json> load_records(const std::string& dir) {
  std::vector<json> out;
  if (!fs::is_directory(dir)) fail("report --in {}: not a folder", dir);
  const std::string res = dir + "/results.jsonl";
  if (fs::exists(res)) {
    repair_and_read_keys(res);  // validates every line (and cuts a torn tail)
    std::ifstream f(res);
    for (std::string l; std::getline(f, l);)
      if (!l.empty()) out.push_back(json::parse(l));
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    json j;
    try {
      j = json::parse(read_file(p.string()));
    } catch (const json::exception& e) {
      fail("{}: not valid JSON: {}", p.string(), e.what());
    }
    if (j.is_object() && str(j, "schema") == "spikenerf.render.v1") out.push_back(j);
  }
  if (out.empty()) fail("report --in {}: no results.jsonl lines and no render reports (*.json)", dir);
  return out;
}

std::vector<size_t> pareto_front(const std::vector<json>& recs, const std::string& key) {
  std::vector<std::pair<double, double>> pts;
  std::vector<size_t> idx;
  for (size_t i = 0; i < recs.size(); ++i) {
    const auto e = num(recs[i], key), p = num(recs[i], "psnr_db");
    if (!kSnn.count(str(recs[i], "backend")) || !e || !p || !(*e > 0)) continue;
    idx.push_back(i);
  }
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    const double ea = *num(recs[a], key), eb = *num(recs[b], key);
    if (ea != eb) return ea < eb;
    return *num(recs[a], "psnr_db") > *num(recs[b], "psnr_db");
  });
  std::vector<size_t> front;
  double best = -1e300;
  for (size_t i : idx) {
    const double p = *num(recs[i], "psnr_db");
    if (p > best) {
      front.push_back(i);
      best = p;
    }
  }
  return front;
}

json LadderRow::to_json() const {
  return {{"point", point},       {"level", level},     {"speed", speed},         {"psnr_db", psnr_db},
          {"psnr_vs_ann_db", psnr_vs_ann_db}, {"energy_paper_j", energy_paper_j}, {"cycles", cycles},
          {"energy_j", energy_j}, {"cycle_err", cycle_err}, {"energy_err", energy_err},
          {"bit_exact_vs_golden", bit_exact_vs_golden}};
}

std::vector<LadderRow> fidelity_ladder(const std::vector<json>& recs) {
  std::map<std::string, std::map<std::string, const json*>> groups;
  for (const auto& r : recs) {
    const std::string b = str(r, "backend");
    if (b == "golden" || b == "systemc" || b == "rtl") groups[design_key(r)][b] = &r;
  }
  // The float rungs, found by what they share with the hardware point.
  auto view_key = [](const json& r) { return fmt::format("{}|{}|{}", scene_of(r), str(r, "views"), str(r, "crop")); };
  auto snn_key = [&](const json& r) {
    return fmt::format("{}|T{}|tt{}|{}", view_key(r), str(r, "T"), str(r, "t_temp"), str(r, "coding"));
  };
  std::map<std::string, const json*> ann_at, ref_at;
  for (const auto& r : recs) {
    if (str(r, "backend") == "ann") ann_at[view_key(r)] = &r;
    if (str(r, "backend") == "reference") ref_at[snn_key(r)] = &r;
  }
  std::vector<LadderRow> rows;
  auto rel = [](std::optional<double> x, std::optional<double> ref) -> json {
    if (!x || !ref || *ref == 0) return nullptr;
    return std::fabs(*x - *ref) / std::fabs(*ref);
  };
  auto opt_json = [](std::optional<double> v) { return v ? json(*v) : json(nullptr); };
  for (const auto& [key, m] : groups) {
    if (m.size() < 2) continue;  // one simulator alone is a design point, not a ladder
    const json* rtl = m.count("rtl") ? m.at("rtl") : nullptr;
    const json& any = *m.begin()->second;
    const json* arch_src = rtl ? rtl : (m.count("systemc") ? m.at("systemc") : nullptr);
    const auto rc = rtl ? num(*rtl, "cycles") : std::nullopt;
    const auto re = rtl ? num(*rtl, "energy_j.snn_arch") : std::nullopt;
    auto add = [&](const std::string& level, const json& r, std::optional<double> cyc, std::optional<double> en,
                   std::optional<double> speed, std::optional<double> paper) {
      LadderRow row;
      row.point = point_label(any);
      row.level = level;
      row.speed = speed.value_or(0);
      row.psnr_db = opt_json(num(r, "psnr_db"));
      row.psnr_vs_ann_db = level == "ann" ? json(nullptr) : opt_json(num(r, "psnr_vs_ann_db"));
      row.energy_paper_j = opt_json(paper);
      row.cycles = opt_json(cyc);
      row.energy_j = opt_json(en);
      // Errors are against rtl, so the rtl rung itself has none to show (not a 0 by construction).
      row.cycle_err = level == "rtl" ? json(nullptr) : rel(cyc, rc);
      row.energy_err = level == "ann" || level == "rtl" ? json(nullptr) : rel(en, re);
      if (const json* b = at_path(r, "bit_exact_vs_golden")) row.bit_exact_vs_golden = *b;
      rows.push_back(row);
    };
    if (auto it = ann_at.find(view_key(any)); it != ann_at.end())
      add("ann", *it->second, std::nullopt, arch_src ? num(*arch_src, "energy_j.ann_arch") : std::nullopt,
          num(*it->second, "sim_samples_per_s"), num(*it->second, "energy_j.ann_paper"));
    if (auto it = ref_at.find(snn_key(any)); it != ref_at.end())
      add("reference", *it->second, std::nullopt, std::nullopt, num(*it->second, "sim_samples_per_s"),
          num(*it->second, "energy_j.snn_paper"));
    // analytic: the closed-form estimate from op counts, when the arch fragment provides it.
    for (const char* lvl : {"golden", "systemc", "rtl"}) {
      if (!m.count(lvl)) continue;
      const json& r = *m.at(lvl);
      if (std::string(lvl) == "golden" && (num(r, "analytic.cycles") || num(r, "analytic.energy_j")))
        add("analytic", r, num(r, "analytic.cycles"), num(r, "analytic.energy_j"), num(r, "analytic.samples_per_s"),
            std::nullopt);
      const auto cyc = std::string(lvl) == "golden" ? std::nullopt : num(r, "cycles");
      add(lvl, r, cyc, num(r, "energy_j.snn_arch"), num(r, "sim_samples_per_s"), num(r, "energy_j.snn_paper"));
    }
  }
  return rows;
}

ReportOutput build_report(const std::string& in_dir, const std::string& out_dir, const std::string& plot_script,
                          const std::string& python) {
  std::vector<json> recs = load_records(in_dir);
  make_dirs(out_dir);
  std::sort(recs.begin(), recs.end(), [](const json& a, const json& b) {
    auto k = [](const json& r) {
      return fmt::format("{}|{:02d}|{:06d}|{:06d}|{}|{}", scene_of(r),
                         r.value("backend", "") == "ann" ? 0 : (r.value("backend", "") == "reference" ? 1 : 2),
                         r.value("T", 0), r.value("t_temp", 0), bits(r), r.value("backend", ""));
    };
    return k(a) < k(b);
  });
  std::map<std::string, double> ann_by_scene;
  for (const auto& r : recs)
    if (str(r, "backend") == "ann" && num(r, "psnr_db")) ann_by_scene[scene_of(r)] = *num(r, "psnr_db");

  std::set<std::string> sweeps, scenes;
  for (const auto& r : recs) {
    if (!str(r, "sweep").empty()) sweeps.insert(str(r, "sweep"));
    scenes.insert(scene_of(r));
  }
  std::string title = "spikenerf report";
  if (!sweeps.empty()) {
    title += ":";
    for (const auto& s : sweeps) title += " " + s;
  }
  Doc d;
  d.heading(1, title);
  {
    std::string sc;
    for (const auto& s : scenes) sc += (sc.empty() ? "" : ", ") + s;
    d.para(fmt::format("{} records from `{}` (scenes: {}). Every number below was measured by `spikenerf render`; "
                       "the JSON keys are those of docs/reports.md.",
                       recs.size(), in_dir, sc));
  }

  // Every design point.
  d.heading(2, "Design points");
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : recs) {
    const auto p = num(r, "psnr_db"), a = ann_psnr(r, ann_by_scene);
    const bool snn = kSnn.count(str(r, "backend")) > 0;
    rows.push_back({scene_of(r), str(r, "backend"), snn ? str(r, "T") : "–", snn ? str(r, "t_temp") : "–",
                    snn ? str(r, "coding") : "–", bits(r), arch_name(r), fmt_num(p),
                    snn && p && a ? fmt_num(*a - *p) : "–", fmt_num(num(r, "psnr_vs_ann_db")), fmt_num(num(r, "ssim"), "{:.4f}"),
                    fmt_sci(num(r, "ops.ac")), fmt_num(num(r, "energy_ratio_paper")), fmt_num(num(r, "energy_ratio_arch")),
                    fmt_sci(num(r, "fps")), fmt_sci(num(r, "cycles")),
                    fmt_num(num(r, "samples.saved_fraction").has_value() ? std::optional<double>(100 * *num(r, "samples.saved_fraction")) : std::nullopt, "{:.1f}"),
                    fmt_sci(num(r, "sim_samples_per_s")), fmt_num(num(r, "wall_s"), "{:.1f}")});
  }
  d.table({"scene", "backend", "T", "T_temp", "coding", "w/v bits", "arch", "PSNR dB", "loss vs ANN dB", "PSNR vs ANN render dB",
           "SSIM", "ACs", "ratio (paper)", "ratio (arch)", "fps", "cycles", "samples saved %", "sim samples/s", "wall s"},
          rows);

  // Pareto frontiers.
  for (const auto& [key, name] : std::vector<std::pair<std::string, std::string>>{{"energy_j.snn_paper", "paper model"},
                                                                                  {"energy_j.snn_arch", "arch model"}}) {
    const auto front = pareto_front(recs, key);
    if (front.empty()) continue;
    d.heading(2, "Pareto frontier: PSNR against energy (" + name + ")");
    std::vector<std::vector<std::string>> fr;
    for (size_t i : front) {
      const auto& r = recs[i];
      const auto p = num(r, "psnr_db"), a = ann_psnr(r, ann_by_scene);
      fr.push_back({point_label(r), fmt_sci(num(r, key)), fmt_num(p), p && a ? fmt_num(*a - *p) : "–",
                    fmt_num(num(r, key == "energy_j.snn_paper" ? "energy_ratio_paper" : "energy_ratio_arch"))});
    }
    d.table({"point", "energy J", "PSNR dB", "loss vs ANN dB", "energy ratio"}, fr);
  }

  // The arch model per frame (issue 14): energy, nJ/sample beside ICARUS, EDP, fps, area; the
  // breakdown, the SRAM sensitivity, the per-layer break-even and the dataflow model.
  {
    std::vector<const json*> ar;
    for (const auto& r : recs)
      if (num(r, "energy_j.snn_arch") && num(r, "energy_j.ann_arch")) ar.push_back(&r);
    if (!ar.empty()) {
      d.heading(2, "Arch model per frame (SNN against the iso-area ANN)");
      d.para(fmt::format(
          "Energies of the rendered samples scaled to one full frame (× frame pixels / rendered rays); nJ per "
          "evaluated sample beside ICARUS's {} nJ/sample (40 nm, TOG 2022). Time: the measured cycles (systemc, rtl), "
          "else the dataflow model's event estimate (golden). EDP = energy × latency per frame. `time_batched` columns "
          "are the dataflow model's best (W, B): an analytic estimate whose counts equal SystemC's time_batched execution (cycles estimated; SystemC and the RTL execute time_batched cycle-equal to each other).",
          kIcarusNjPerSample));
      std::vector<std::vector<std::string>> rows, brk, sens, tb, be;
      for (const json* rp : ar) {
        const json& r = *rp;
        const double rays = num(r, "rays").value_or(0), frame = num(r, "width").value_or(0) * num(r, "height").value_or(0);
        const double scale = rays > 0 ? frame / rays : 0, samples = num(r, "samples.evaluated").value_or(0);
        // Golden has no cycles (no leakage in energy_j.snn_arch): its event energy is the
        // dataflow model's, which the check ties to the counters.
        const bool ev_model = num(r, "cycles").value_or(0) == 0 && num(r, "dataflow_model.event.total").has_value();
        const double es = ev_model ? *num(r, "dataflow_model.event.total") : *num(r, "energy_j.snn_arch");
        const double ea = *num(r, "energy_j.ann_arch");
        std::optional<double> clk = num(r, "dataflow_model.clock_hz");
        if (!clk && num(r, "energy_j.ann_arch.latency_s").value_or(0) > 0)  // the iso-area pairs share one clock
          clk = num(r, "energy_j.ann_arch.cycles").value_or(0) / *num(r, "energy_j.ann_arch.latency_s");
        double t_snn = num(r, "latency_s.total").value_or(0);
        if (t_snn <= 0 && clk && num(r, "dataflow_model.event.cycles")) t_snn = *num(r, "dataflow_model.event.cycles") / *clk;
        const double t_ann = num(r, "energy_j.ann_arch.latency_s").value_or(0);
        const auto tbe = num(r, "dataflow_model.best.total");
        const auto tbc = num(r, "dataflow_model.best.cycles");
        const double t_tb = tbc && clk ? *tbc / *clk : 0;
        auto mj = [&](double j) { return fmt::format("{:.3f}", j * scale * 1e3); };
        auto nj = [&](double j) { return samples > 0 ? fmt::format("{:.1f}", j / samples * 1e9) : std::string("–"); };
        auto fps = [&](double t) { return t > 0 && scale > 0 ? fmt::format("{:.3g}", 1.0 / (t * scale)) : std::string("–"); };
        auto edp = [&](double j, double t) { return t > 0 ? fmt::format("{:.3g}", j * scale * t * scale) : std::string("–"); };
        const std::string res = fmt::format("{}×{}", str(r, "width"), str(r, "height"));
        // The program's file name leads: it tells runs apart that the label does not (the model,
        // a bias shift).
        const std::string prog = str(r, "program");
        const std::string pt = (prog.empty() ? "" : "`" + fs::path(prog).stem().string() + "` ") + point_label(r) + (str(r, "crop").empty() || str(r, "crop") == "null" ? "" : " crop " + str(r, "crop")) +
                               (ev_model ? " (event: model)" : "");
        rows.push_back({pt, res, fmt_num(num(r, "psnr_db")), fmt_num(num(r, "ann.psnr_db")), mj(es), mj(ea),
                        fmt::format("{:.4f}", es > 0 ? ea / es : 0.0), nj(es), nj(ea),
                        tbe ? mj(*tbe) : "–", tbe ? nj(*tbe) : "–", fmt_num(num(r, "dataflow_model.best.ratio_ann_over_snn"), "{:.4f}"),
                        fps(t_snn), fps(t_ann), tbe ? fps(t_tb) : "–", edp(es, t_snn), edp(ea, t_ann),
                        fmt_num(num(r, "area_mm2.snn"), "{:.3f}"), fmt_num(num(r, "area_mm2.ann"), "{:.3f}")});
        // Breakdown (fractions of each machine's total).
        for (const auto& [key, who] : std::vector<std::pair<std::string, std::string>>{
                 {ev_model ? "dataflow_model.event.per_component" : "energy_j.snn_arch.per_component",
                  ev_model ? "SNN event (model)" : "SNN event"},
                 {"dataflow_model.best.per_component", "SNN time_batched (model)"},
                 {"energy_j.ann_arch.per_component", "ANN"}}) {
          const json* pc = at_path(r, key);
          if (!pc || !pc->is_object()) continue;
          double tot = 0;
          for (const auto& [k, v] : pc->items()) tot += v.get<double>();
          std::vector<std::pair<double, std::string>> parts;
          for (const auto& [k, v] : pc->items())
            if (v.get<double>() > 0.005 * tot) parts.push_back({v.get<double>(), k});
          std::sort(parts.rbegin(), parts.rend());
          std::string cell;
          for (const auto& [v, k] : parts) cell += fmt::format("{}{} {:.3f} ({:.0f}%)", cell.empty() ? "" : ", ", k, v * scale * 1e3, 100 * v / tot);
          brk.push_back({pt, who, fmt::format("{:.3f}", tot * scale * 1e3), cell});
        }
        if (!ev_model) {  // golden's sensitivity has no leakage: left out
          sens.push_back({pt, fmt_num(num(r, "energy_j.sensitivity.sram_half.ratio_ann_over_snn"), "{:.4f}"),
                          fmt_num(num(r, "energy_ratio_arch"), "{:.4f}"),
                          fmt_num(num(r, "energy_j.sensitivity.sram_double.ratio_ann_over_snn"), "{:.4f}")});
        }
        if (tbe && num(r, "dataflow_model.best.sensitivity.sram_half.ratio_ann_over_snn"))  // the model's best point
          sens.push_back({pt + " time_batched W=" + str(r, "dataflow_model.best.window") + " B=" +
                              str(r, "dataflow_model.best.batch") + " (model)",
                          fmt_num(num(r, "dataflow_model.best.sensitivity.sram_half.ratio_ann_over_snn"), "{:.4f}"),
                          fmt_num(num(r, "dataflow_model.best.ratio_ann_over_snn"), "{:.4f}"),
                          fmt_num(num(r, "dataflow_model.best.sensitivity.sram_double.ratio_ann_over_snn"), "{:.4f}")});
        if (tbe) {
          tb.push_back({pt, str(r, "dataflow_model.best.window"), str(r, "dataflow_model.best.batch"), mj(*tbe),
                        fmt_num(num(r, "dataflow_model.best.ratio_ann_over_snn"), "{:.4f}"),
                        str(r, "dataflow_model.best.largest_term"),
                        fmt_num(num(r, "dataflow_model.best.largest_term_fraction").has_value()
                                    ? std::optional<double>(100 * *num(r, "dataflow_model.best.largest_term_fraction"))
                                    : std::nullopt, "{:.0f}%"),
                        mj(num(r, "dataflow_model.best.leakage").value_or(0)), mj(num(r, "dataflow_model.ann_j").value_or(0)),
                        mj(num(r, "dataflow_model.event.total").value_or(0)),
                        fmt_num(num(r, "dataflow_model.best.area_mm2"), "{:.3f}"),
                        fmt_num(num(r, "dataflow_model.ann_area_mm2"), "{:.3f}"), iso_area_cell(r),
                        str(r, "dataflow_model.check.equal")});
        }
        if (const json* b = at_path(r, "energy_j.break_even"); b && b->is_array())
          for (const auto& l : *b)
            be.push_back({pt, l["layer"].dump(), fmt::format("{}→{}", l["fan_in"].dump(), l["n_out"].dump()),
                          fmt::format("{:.2f}", l["rate_T_measured"].get<double>()),
                          fmt::format("{:.1f}", l["T_eff_measured"].get<double>()),
                          fmt::format("{:.2f}", l["rate_T_break_even"].get<double>()),
                          fmt::format("{:.1f}", l["T_break_even_at_zero_spikes"].get<double>()),
                          fmt::format("{:.3g}", l["snn_j_per_sample"].get<double>()),
                          fmt::format("{:.3g}", l["ann_j_per_sample"].get<double>())});
      }
      d.table({"point", "frame", "PSNR dB", "ANN PSNR dB", "SNN mJ/frame", "ANN mJ/frame", "ANN/SNN", "SNN nJ/sample",
               "ANN nJ/sample", "time_batched mJ/frame", "time_batched nJ/sample", "time_batched ANN/SNN", "SNN fps",
               "ANN fps", "time_batched fps", "SNN EDP J·s", "ANN EDP J·s", "SNN mm²", "ANN mm²"},
              rows);
      d.heading(3, "Breakdown per frame (mJ, share of the machine's total)");
      d.table({"point", "machine", "total mJ/frame", "components"}, brk);
      d.heading(3, "Sensitivity of ANN/SNN to the SRAM energy per bit (every SRAM of both machines scaled)");
      d.table({"point", "SRAM ×0.5", "SRAM ×1", "SRAM ×2"}, sens);
      if (!tb.empty()) {
        d.heading(3, "time_batched dataflow (model): best (W, B) and the term that limits it");
        d.table({"point", "W", "B", "mJ/frame", "ANN/SNN", "largest term", "share", "its leakage mJ/frame",
                 "ANN mJ/frame", "event model mJ/frame", "SNN mm² (point)", "ANN mm²",
                 "iso-area (within 2%): best / event / W×B points", "event model = counters"},
                tb);
      }
      d.heading(3, "Break-even per layer: spikes per source neuron per sample (rate × T) where SNN = ANN");
      d.para("rate × T at the measured T_eff (0: the per-step costs alone exceed the ANN's); the T below which a "
             "layer without spikes is cheaper than on the ANN; both from energy_j.break_even (event dataflow).");
      d.table({"point", "layer", "fan_in→n_out", "measured rate×T", "T_eff", "break-even rate×T", "T at zero spikes",
               "SNN J/sample", "ANN J/sample"},
              be);
    }
  }

  // Against the paper's best ratio.
  {
    d.heading(2, fmt::format("Against the paper: loss ≤ {} dB and energy ratio > {}×", kLossBudgetDb, kPaperBestRatio));
    const json* best = nullptr;
    const json* best_ok_loss = nullptr;
    for (const auto& r : recs) {
      const auto p = num(r, "psnr_db"), a = ann_psnr(r, ann_by_scene), ratio = num(r, "energy_ratio_paper");
      if (!kSnn.count(str(r, "backend")) || !p || !a || !ratio) continue;
      if (*a - *p <= kLossBudgetDb) {
        if (!best_ok_loss || *ratio > *num(*best_ok_loss, "energy_ratio_paper")) best_ok_loss = &r;
        if (*ratio > kPaperBestRatio && (!best || *ratio > *num(*best, "energy_ratio_paper"))) best = &r;
      }
    }
    if (best) {
      d.para(fmt::format("Yes: {} loses {:.3f} dB against the ANN at a paper-model energy ratio of {:.3f}× (the paper's "
                         "best is {}×).",
                         point_label(*best), *ann_psnr(*best, ann_by_scene) - *num(*best, "psnr_db"),
                         *num(*best, "energy_ratio_paper"), kPaperBestRatio));
    } else if (best_ok_loss) {
      d.para(fmt::format("No point beats {}× within {} dB. The best ratio within the loss budget is {:.3f}× ({}). "
                         "The frontier above shows what the measured points trade.",
                         kPaperBestRatio, kLossBudgetDb, *num(*best_ok_loss, "energy_ratio_paper"), point_label(*best_ok_loss)));
    } else {
      d.para("No SNN point with an ANN baseline stays within the loss budget; see the frontier above.");
    }
  }

  // Scene-adaptive work.
  {
    std::vector<std::vector<std::string>> sr;
    for (const auto& r : recs) {
      const json* o = at_path(r, "options");
      if (!o) continue;
      const bool occ = o->value("occupancy", false), es = o->value("early_stop", false);
      sr.push_back({point_label(r), occ ? "on" : "off", es ? "on" : "off", str(r, "samples.total"), str(r, "samples.evaluated"),
                    str(r, "samples.skipped_occupancy"), str(r, "samples.skipped_early"), str(r, "samples.stopped_ets"),
                    fmt_num(num(r, "samples.saved_fraction").has_value() ? std::optional<double>(100 * *num(r, "samples.saved_fraction")) : std::nullopt, "{:.1f}"),
                    fmt_num(num(r, "psnr_db"))});
    }
    d.heading(2, "Scene-adaptive work");
    d.para("Samples that reach the backend after the occupancy grid and early ray termination, and the samples the ETS "
           "stops at T_temp.");
    d.table({"point", "occupancy", "early stop", "samples", "evaluated", "skipped (grid)", "skipped (early)", "stopped (ETS)",
             "saved %", "PSNR dB"},
            sr);
  }

  // Fidelity ladder.
  const auto ladder = fidelity_ladder(recs);
  d.heading(2, "Fidelity ladder");
  d.para("The same design point, views and crop through every rung: ANN float, reference SNN (float), golden (fixed "
         "point), systemc, rtl. PSNR against ground truth and against the ANN's render; energy in the paper's model "
         "(ANN: Eq. 22 MACs × 3.2 pJ; SNN: Eq. 23 ACs × 0.1 pJ) and in the arch model (the ann row: the ANN "
         "accelerator on the same samples); each simulator's speed against its cycle and energy error relative to "
         "rtl (golden is functional: it has no cycles; the rtl row is the reference and shows no error).");
  {
    std::vector<std::vector<std::string>> lr;
    auto pct = [](const json& v) { return v.is_null() ? std::string("–") : fmt::format("{:.3f}%", 100 * v.get<double>()); };
    auto n3 = [](const json& v) { return v.is_null() ? std::string("–") : fmt::format("{:.3f}", v.get<double>()); };
    auto sci = [](const json& v) { return v.is_null() ? std::string("–") : fmt::format("{:.3g}", v.get<double>()); };
    for (const auto& row : ladder)
      lr.push_back({row.point, row.level, n3(row.psnr_db), n3(row.psnr_vs_ann_db), sci(row.energy_paper_j), sci(row.energy_j),
                    fmt_sci(row.speed), row.cycles.is_null() ? "–" : fmt::format("{:.0f}", row.cycles.get<double>()),
                    pct(row.cycle_err), pct(row.energy_err),
                    row.bit_exact_vs_golden.is_null() ? "–" : (row.bit_exact_vs_golden.get<bool>() ? "yes" : "NO")});
    d.table({"point", "rung", "PSNR dB", "PSNR vs ANN render dB", "energy J (paper)", "energy J (arch)", "samples/s", "cycles",
             "cycle error", "arch energy error", "bit-exact vs golden"},
            lr);
  }

  // Plots.
  ReportOutput out;
  if (!plot_script.empty()) {
    const std::string plots = out_dir + "/plots";
    make_dirs(plots);
    const std::string rec_path = out_dir + "/records.json", lad_path = out_dir + "/ladder.json";
    write_file_atomic(rec_path, json(recs).dump());
    json lj = json::array();
    for (const auto& r : ladder) lj.push_back(r.to_json());
    write_file_atomic(lad_path, lj.dump());
    const std::string log = out_dir + "/plot.log";
    fs::remove(log);
    const int rc = run_process({python, plot_script, "--in", rec_path, "--ladder", lad_path, "--out", plots}, log);
    if (rc != 0) fail("report: {} {} failed (exit {}), see {}", python, plot_script, rc, log);
    std::ifstream f(log);
    for (std::string l; std::getline(f, l);)
      if (l.size() > 4 && l.substr(l.size() - 4) == ".png") out.plots.push_back(l);
    d.heading(2, "Plots");
    for (const auto& p : out.plots) {
      const std::string rel = "plots/" + fs::path(p).filename().string();
      d.image(rel, fs::path(p).stem().string());
    }
  }
  out.markdown = d.markdown();
  out.html = d.html(title);
  write_file_atomic(out_dir + "/report.md", out.markdown);
  write_file_atomic(out_dir + "/report.html", out.html);
  return out;
}

}  // namespace spikenerf::reports
