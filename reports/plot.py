#!/usr/bin/env python3
"""Plots of a spikenerf report (called by `spikenerf report`, reports/src/report.cpp).

Input: a JSON array of records, each a render report (docs/reports.md) with an optional
"point" object (the sweep point). Output: PNG files in --out; a plot whose data is absent is
skipped. Prints one line per file written.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SNN = ("reference", "golden", "systemc", "rtl")
PAPER_BEST = 2.27


def get(r, path, default=None):
    cur = r
    for k in path.split("."):
        if not isinstance(cur, dict) or k not in cur or cur[k] is None:
            return default
        cur = cur[k]
    return cur


def getn(r, path):
    """A number at path; an object with "total" (the arch energy breakdown) gives its total."""
    v = get(r, path)
    if isinstance(v, dict):
        v = v.get("total")
    return v if isinstance(v, (int, float)) else None


def scene(r):
    """The sweep's scene name (one dataset may be two scenes with different options), else the dataset's."""
    return (r.get("point") or {}).get("scene") or r.get("scene")


def label(r):
    p = r.get("point") or {}
    parts = [scene(r) or "?", r.get("backend", "?")]
    if p.get("weight_bits"):
        parts.append("w%d" % p["weight_bits"])
    if p.get("arch"):
        parts.append(os.path.basename(str(p["arch"])))
    return " ".join(parts)


def save(fig, out, name, written):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)


def finish(ax, xlabel, ylabel, title, legend_size=7):
    """The common frame of the log-x scatter plots."""
    ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=legend_size)
    ax.grid(alpha=0.3, which="both")


def series(records, key_fn, x_fn, y_fn, filt=lambda r: True):
    groups = {}
    for r in records:
        if not filt(r):
            continue
        x, y = x_fn(r), y_fn(r)
        if x is None or y is None or (isinstance(y, float) and not math.isfinite(y)):
            continue
        groups.setdefault(key_fn(r), []).append((x, y))
    return {k: sorted(v) for k, v in groups.items()}


def ann_psnr(records):
    """ANN PSNR per scene: from ann records, else from the SNN records' baseline."""
    out = {}
    for r in records:
        if r.get("backend") == "ann":
            out[scene(r)] = r.get("psnr_db")
    for r in records:
        v = get(r, "ann.psnr_db")
        if v is not None:
            out.setdefault(scene(r), v)
    return out


def is_t_sweep(r):
    return r.get("backend") in SNN and r.get("T") is not None and r.get("t_temp") == r.get("T")


def plot_psnr_vs_t(records, out, written):
    s = series(records, label, lambda r: r.get("T"), lambda r: r.get("psnr_db"), is_t_sweep)
    if not s:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, v in sorted(s.items()):
        ax.plot([a for a, _ in v], [b for _, b in v], marker="o", label=k)
    for scene, p in ann_psnr(records).items():
        if p is not None:
            ax.axhline(p, linestyle="--", color="grey", linewidth=1)
            ax.annotate("ANN %s %.2f dB" % (scene, p), (ax.get_xlim()[0], p), fontsize=7, va="bottom")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("T (time steps, no ETS)")
    ax.set_ylabel("PSNR vs ground truth [dB]")
    ax.set_title("PSNR against T")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save(fig, out, "psnr_vs_T.png", written)


def pareto(pts):
    """Points (energy, psnr, label): the frontier of minimum energy for maximum PSNR."""
    front, best = [], -1e9
    for e, p, l in sorted(pts, key=lambda t: (t[0], -t[1])):
        if p > best:
            front.append((e, p, l))
            best = p
    return front


def plot_pareto(records, out, written, key, name, title):
    pts = []
    for r in records:
        if r.get("backend") not in SNN:
            continue
        e, p = getn(r, key), r.get("psnr_db")
        if e is None or p is None or e <= 0:
            continue
        p2 = r.get("point") or {}
        l = "%s T%s tt%s %s" % (r.get("backend"), r.get("T"), r.get("t_temp"), ("w%s" % p2.get("weight_bits")) if p2.get("weight_bits") else "")
        pts.append((e, p, l))
    if not pts:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.scatter([e for e, _, _ in pts], [p for _, p, _ in pts], s=14, alpha=0.6, label="design points")
    f = pareto(pts)
    ax.plot([e for e, _, _ in f], [p for _, p, _ in f], color="C3", marker="o", label="Pareto frontier")
    for e, p, l in f:
        ax.annotate(l, (e, p), fontsize=6, xytext=(3, -8), textcoords="offset points")
    ann_key = key.replace("snn_", "ann_")
    for r in records:
        if r.get("backend") == "ann" and getn(r, ann_key) is not None:
            ax.scatter([getn(r, ann_key)], [r.get("psnr_db")], marker="*", s=120, color="k", label="ANN (%s)" % scene(r))
    finish(ax, "energy per render [J] (%s)" % key, "PSNR vs ground truth [dB]", title)
    save(fig, out, name, written)


def plot_pareto_ratio(records, out, written):
    """PSNR change against each point's own ANN baseline (same views and options) versus the
    paper-model energy ratio ANN/SNN; higher is better on both axes. The acceptance box of
    issue 8: loss <= 0.3 dB and a ratio above the paper's best."""
    pts = []
    for r in records:
        if r.get("backend") not in SNN:
            continue
        q, p, a = r.get("energy_ratio_paper"), r.get("psnr_db"), get(r, "ann.psnr_db")
        if q is None or p is None or a is None:
            continue
        p2 = r.get("point") or {}
        l = "T%s tt%s %s%s" % (r.get("T"), r.get("t_temp"), (r.get("coding") or "")[:3],
                               (" w%s" % p2["weight_bits"]) if p2.get("weight_bits") else "")
        pts.append((q, p - a, l, r.get("coding"), scene(r)))
    if not pts:
        return
    scenes = sorted({t[4] for t in pts})
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for i, sc in enumerate(scenes):
        for coding, m in (("poisson", "o"), ("deterministic", "s")):
            sel = [t for t in pts if t[4] == sc and t[3] == coding]
            if sel:
                ax.scatter([t[0] for t in sel], [t[1] for t in sel], s=22, alpha=0.7, marker=m, color="C%d" % i,
                           label="%s, %s coding" % (sc, coding))
    front, best = [], -1e9
    for q, d, l, _, sc in sorted(pts, key=lambda t: (-t[0], -t[1])):
        if d > best:
            front.append((q, d, l if len(scenes) == 1 else "%s %s" % (sc, l)))
            best = d
    ax.plot([t[0] for t in front], [t[1] for t in front], color="C3", linewidth=1, label="Pareto frontier")
    lo = max(-8.0, min(t[1] for t in pts) - 0.5)
    below = sum(1 for t in pts if t[1] < lo)
    for i, (q, d, l) in enumerate(front):
        if d >= lo:
            ax.annotate(l, (q, d), fontsize=6, xytext=(4, 5 if i % 2 else -10), textcoords="offset points")
    ax.axhline(0, color="k", linewidth=1, label="the ANN (each point's own baseline)")
    ax.axhline(-0.3, color="grey", linewidth=1, linestyle="--", label="ANN - 0.3 dB")
    ax.axvline(PAPER_BEST, color="grey", linewidth=1, linestyle=":", label="paper's best ratio %.2fx" % PAPER_BEST)
    ax.fill_between([PAPER_BEST, max(t[0] for t in pts) * 1.2], -0.3, 1.0, color="C2", alpha=0.12,
                    label="target: loss <= 0.3 dB, ratio > %.2fx" % PAPER_BEST)
    ax.set_ylim(lo, 1.0)
    finish(ax, "energy ratio ANN / SNN (paper model: 3.2 pJ/MAC, 0.1 pJ/AC)", "PSNR - ANN PSNR [dB]",
           "PSNR change against the ANN vs paper-model energy ratio" + (" (%d points below)" % below if below else ""),
           legend_size=6)
    save(fig, out, "pareto_ratio_paper.png", written)


def plot_latency(records, out, written):
    s = series(records, label, lambda r: r.get("fps"), lambda r: r.get("psnr_db"),
               lambda r: r.get("backend") in ("systemc", "rtl") and r.get("fps"))
    if not s:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, v in sorted(s.items()):
        ax.scatter([a for a, _ in v], [b for _, b in v], label=k)
    finish(ax, "frames per second at the spec's clock (modelled)", "PSNR [dB]", "PSNR against throughput")
    save(fig, out, "psnr_vs_fps.png", written)


def plot_t_temp(records, out, written):
    recs = [r for r in records if r.get("backend") in SNN and r.get("t_temp") is not None and r.get("T")
            and r.get("t_temp") < r.get("T")]
    if not recs:
        return
    groups = {}
    for r in records:
        if r.get("backend") in SNN and r.get("t_temp") is not None and r.get("T"):
            groups.setdefault((label(r), r.get("T")), []).append(r)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax2 = ax.twinx()
    for i, ((lab, T), rs) in enumerate(sorted(groups.items())):
        if not any(r["t_temp"] < T for r in rs):
            continue
        rs = sorted(rs, key=lambda r: r["t_temp"])
        ax.plot([r["t_temp"] for r in rs], [r.get("psnr_db") for r in rs], marker="o", color="C%d" % i, label="%s T=%d PSNR" % (lab, T))
        ax2.plot([r["t_temp"] for r in rs], [r.get("energy_ratio_paper") for r in rs], marker="s", linestyle="--",
                 color="C%d" % i, label="%s T=%d ratio" % (lab, T))
    ax2.axhline(PAPER_BEST, color="grey", linewidth=1, linestyle=":")
    ax.set_xlabel("T_temp (ETS phase-1 steps)")
    ax.set_ylabel("PSNR [dB] (solid)")
    ax2.set_ylabel("paper energy ratio ANN/SNN (dashed)")
    ax.set_title("T_temp sweep (Fig. 9)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=6)
    ax.grid(alpha=0.3)
    save(fig, out, "t_temp_sweep.png", written)


def stacked(records, out, written, field, name, title):
    def parts(r):
        v = get(r, field)
        if isinstance(v, list):
            return {"layer %d" % i: x for i, x in enumerate(v)}
        return v if isinstance(v, dict) else None
    recs = [r for r in records if parts(r)]
    if not recs:
        return
    recs = recs[:24]
    comps = sorted({k for r in recs for k, v in parts(r).items() if isinstance(v, (int, float))})
    fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(recs) + 2), 4.5))
    bottom = [0.0] * len(recs)
    for i, c in enumerate(comps):
        vals = [float(parts(r).get(c, 0) or 0) for r in recs]
        ax.bar(range(len(recs)), vals, bottom=bottom, label=c, color="C%d" % (i % 10))
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_xticks(range(len(recs)))
    ax.set_xticklabels(["%s\nT%s tt%s" % (label(r), r.get("T"), r.get("t_temp")) for r in recs], rotation=60, fontsize=6, ha="right")
    ax.set_ylabel("energy [J]")
    ax.set_title(title)
    ax.legend(fontsize=6, ncol=2)
    save(fig, out, name, written)


def plot_snn_vs_ann(records, out, written):
    recs = [r for r in records if r.get("backend") in SNN and get(r, "energy_j.snn_paper") and get(r, "energy_j.ann_paper")]
    if not recs:
        return
    recs = recs[:24]
    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(recs) + 2), 4.5))
    x = range(len(recs))
    w = 0.2
    cols = [("energy_j.ann_paper", "ANN paper"), ("energy_j.snn_paper", "SNN paper"),
            ("energy_j.ann_arch", "ANN accelerator (arch)"), ("energy_j.snn_arch", "SNN accelerator (arch)")]
    for i, (k, l) in enumerate(cols):
        vals = [get(r, k) for r in recs]
        vals = [v.get("total") if isinstance(v, dict) else v for v in vals]
        if not any(vals):
            continue
        ax.bar([xi + (i - 1.5) * w for xi in x], [v or 0 for v in vals], width=w, label=l)
    ax.set_yscale("log")
    ax.set_xticks(list(x))
    ax.set_xticklabels(["%s\nT%s tt%s" % (label(r), r.get("T"), r.get("t_temp")) for r in recs], rotation=60, fontsize=6, ha="right")
    ax.set_ylabel("energy per render [J]")
    ax.set_title("SNN against ANN (paper op-count model and arch model)")
    ax.legend(fontsize=7)
    save(fig, out, "snn_vs_ann.png", written)


def arch_records(records):
    return [r for r in records if getn(r, "energy_j.snn_arch") and getn(r, "energy_j.ann_arch")][:12]  # every record of reports/energy (11)


def frame_scale(r):
    rays = r.get("rays") or 0
    return (r.get("width", 0) * r.get("height", 0)) / rays if rays else 0


def short(r):
    a = os.path.basename(str(r.get("arch") or "")).replace(".yaml", "")
    prog = os.path.splitext(os.path.basename(str(r.get("program") or "")))[0]  # tells models apart
    return "%s T%s %s%s" % (a, r.get("T"), r.get("backend"), " " + prog if prog else "")


def plot_energy_breakdown(records, out, written):
    """Stacked per-frame energy of the SNN (event; time_batched model) and the iso-area ANN."""
    recs = arch_records(records)
    if not recs:
        return
    bars = []
    for r in recs:
        k = frame_scale(r) * 1e3
        ev = "dataflow_model.event.per_component" if not r.get("cycles") and get(r, "dataflow_model.event") else "energy_j.snn_arch.per_component"
        for key, who in ((ev, "SNN event" + ("*" if ev.startswith("dataflow") else "")),
                         ("dataflow_model.best.per_component", "SNN time_batched*"),
                         ("energy_j.ann_arch.per_component", "ANN")):
            pc = get(r, key)
            if isinstance(pc, dict):
                bars.append(("%s\n%s" % (short(r), who), {c: v * k for c, v in pc.items()}))
    comps = sorted({c for _, pc in bars for c, v in pc.items() if v > 0})
    totals = [sum(pc.values()) for _, pc in bars]
    fig, (ax0, ax) = plt.subplots(2, 1, figsize=(max(6, 0.7 * len(bars) + 2), 8), sharex=True,
                                  gridspec_kw={"height_ratios": [1, 2]})
    ax0.bar(range(len(bars)), totals, color="0.4")
    for i, b in enumerate(totals):
        ax0.text(i, b, "%.3g" % b, ha="center", va="bottom", fontsize=6)
    ax0.set_yscale("log")
    ax0.set_ylabel("energy per frame [mJ]")
    ax0.set_title("Energy per frame (arch model; *analytic dataflow model) and its breakdown")
    bottom = [0.0] * len(bars)
    for i, c in enumerate(comps):
        vals = [pc.get(c, 0) / t if t else 0 for (_, pc), t in zip(bars, totals)]
        ax.bar(range(len(bars)), vals, bottom=bottom, label=c, color=plt.cm.tab20(i % 20))
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_xticks(range(len(bars)))
    ax.set_xticklabels([n for n, _ in bars], rotation=60, fontsize=6, ha="right")
    ax.set_ylabel("share of the machine's energy")
    ax.legend(fontsize=6, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.35))
    save(fig, out, "energy_breakdown.png", written)


def plot_break_even(records, out, written):
    """Per layer: the spike rate x T where SNN = ANN energy, against T, with the measured layers."""
    recs = [r for r in arch_records(records) if get(r, "energy_j.break_even")][:4]
    if not recs:
        return
    fig, axes = plt.subplots(1, len(recs), figsize=(5 * len(recs), 4.2), squeeze=False)
    for ax, r in zip(axes[0], recs):
        layers = get(r, "energy_j.break_even")
        tmax = max(2.0, max(l["T_eff_measured"] for l in layers) * 1.5)
        ts = [1 + i * (tmax - 1) / 200 for i in range(201)]
        for i, l in enumerate(layers):
            ys = [max(0.0, (l["ann_j_per_sample"] - t * l["per_step_j"]) / l["per_source_spike_j"]) for t in ts]
            c = "C%d" % (i % 10)
            ax.plot(ts, ys, color=c, lw=1, label="L%d %d->%d break-even" % (l["layer"], l["fan_in"], l["n_out"]))
            ax.plot([l["T_eff_measured"]], [l["rate_T_measured"]], "o", color=c, ms=5)
        ax.set_yscale("symlog", linthresh=0.01)
        ax.set_xlabel("T (mean steps per sample)")
        ax.set_ylabel("spike rate x T (spikes per source neuron per sample)")
        ax.set_title("%s: SNN cheaper below a line; dots measured" % short(r), fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=5)
    save(fig, out, "break_even.png", written)


def plot_dataflow_grid(records, out, written):
    """ANN/SNN of the time_batched model over the window W and the sample batch B."""
    recs = [r for r in records if get(r, "dataflow_model.time_batched")]
    recs = sorted(recs, key=lambda r: -get(r, "dataflow_model.best.ratio_ann_over_snn"))[:4]  # the best four
    if not recs:
        return
    fig, axes = plt.subplots(1, len(recs), figsize=(4.6 * len(recs), 4), squeeze=False)
    for ax, r in zip(axes[0], recs):
        g = get(r, "dataflow_model.grid")
        W, B = g["windows"], g["batches"]
        pts = get(r, "dataflow_model.time_batched")
        z = [[pts[i * len(B) + j]["ratio_ann_over_snn"] for j in range(len(B))] for i in range(len(W))]
        im = ax.imshow(z, origin="lower", cmap="viridis", aspect="auto")
        for i in range(len(W)):
            for j in range(len(B)):
                iso = pts[i * len(B) + j].get("iso_area", True)  # "*": breaks iso-area with its ANN
                ax.text(j, i, "%.3f%s" % (z[i][j], "" if iso else "*"), ha="center", va="center", fontsize=5, color="w")
        ax.set_xticks(range(len(B)))
        ax.set_xticklabels(B)
        ax.set_yticks(range(len(W)))
        ax.set_yticklabels(W)
        ax.set_xlabel("sample batch B")
        ax.set_ylabel("time window W")
        ax.set_title("%s\nANN/SNN, time_batched (model; * not iso-area)" % short(r), fontsize=7)
        fig.colorbar(im, ax=ax)
    save(fig, out, "dataflow_grid.png", written)


def plot_sensitivity(records, out, written):
    recs = [r for r in arch_records(records) if get(r, "energy_j.sensitivity") and r.get("cycles")]
    if not recs:
        return
    fig, ax = plt.subplots(figsize=(max(5, 1.2 * len(recs) + 2), 4))
    w = 0.25
    for i, (k, l) in enumerate((("energy_j.sensitivity.sram_half.ratio_ann_over_snn", "SRAM x0.5"),
                                ("energy_ratio_arch", "SRAM x1"),
                                ("energy_j.sensitivity.sram_double.ratio_ann_over_snn", "SRAM x2"))):
        ax.bar([x + (i - 1) * w for x in range(len(recs))], [getn(r, k) or 0 for r in recs], width=w, label=l)
    ax.set_xticks(range(len(recs)))
    ax.set_xticklabels([short(r) for r in recs], rotation=30, fontsize=7, ha="right")
    ax.set_ylabel("ANN / SNN energy (arch model)")
    ax.set_title("Sensitivity to the SRAM energy per bit")
    ax.legend(fontsize=7)
    save(fig, out, "sensitivity_sram.png", written)


def plot_fidelity(ladder, out, written):
    if not ladder:
        return
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, title in ((axes[0], "cycle_err", "cycle error vs rtl"), (axes[1], "energy_err", "energy error vs rtl")):
        for i, lvl in enumerate(("analytic", "golden", "systemc", "rtl")):
            pts = [(row["speed"], row[key]) for row in ladder if row["level"] == lvl and row.get(key) is not None and row.get("speed")]
            if pts:
                ax.scatter([p[0] for p in pts], [max(p[1], 1e-6) for p in pts], label=lvl, s=40, color="C%d" % i)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("simulator speed [samples/s]")
        ax.set_ylabel("|relative error| (1e-6 = exact)")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("Fidelity ladder: speed against error")
    save(fig, out, "fidelity_ladder.png", written)


RUNGS = ("ann", "reference", "golden", "systemc", "rtl")


def plot_ladder_rungs(ladder, out, written):
    """PSNR, energy and simulator speed per rung of the ladder (docs/reports.md)."""
    groups = {}
    for row in ladder:
        if row.get("level") in RUNGS:
            groups.setdefault(row["point"], {})[row["level"]] = row
    groups = {k: v for k, v in groups.items() if len(v) >= 2}
    if not groups:
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    xs = list(range(len(RUNGS)))
    one = len(groups) == 1  # one point: it goes in the title, the legends name the series only
    for i, (point, rows) in enumerate(sorted(groups.items())):
        c = "C%d" % i
        point = "" if one else point + ": "
        def line(ax, key, **kw):
            pts = [(x, rows[r].get(key)) for x, r in zip(xs, RUNGS) if r in rows and rows[r].get(key) is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", color=c, **kw)
        line(axes[0], "psnr_db", label=point + "vs ground truth")
        line(axes[0], "psnr_vs_ann_db", linestyle="--", label=point + "vs ANN render")
        line(axes[1], "energy_paper_j", label=point + "paper model")
        line(axes[1], "energy_j", linestyle="--", label=point + "arch model")
        line(axes[2], "speed", label=point + "wall-clock speed")
    for ax in axes:
        ax.set_xticks(xs)
        ax.set_xticklabels(RUNGS)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6)
    axes[0].set_ylabel("PSNR [dB]")
    axes[0].set_title("quality per rung")
    axes[1].set_yscale("log")
    axes[1].set_ylabel("energy of the render [J]")
    axes[1].set_title("energy per rung")
    axes[2].set_yscale("log")
    axes[2].set_ylabel("simulated samples / s (wall)")
    axes[2].set_title("simulator speed")
    fig.suptitle("Fidelity ladder: ANN float -> reference SNN -> golden -> systemc -> rtl" +
                 ("\n" + next(iter(groups)) if one else ""))
    save(fig, out, "fidelity_ladder_rungs.png", written)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--in", dest="inp", required=True, help="records JSON (array)")
    ap.add_argument("--ladder", help="fidelity ladder rows JSON (array)")
    ap.add_argument("--out", required=True, help="folder for the PNGs")
    a = ap.parse_args()
    with open(a.inp) as f:
        records = json.load(f)
    ladder = []
    if a.ladder:
        with open(a.ladder) as f:
            ladder = json.load(f)
    os.makedirs(a.out, exist_ok=True)
    written = []
    plot_psnr_vs_t(records, a.out, written)
    plot_pareto(records, a.out, written, "energy_j.snn_paper", "pareto_energy_paper.png", "PSNR against energy (paper model)")
    plot_pareto(records, a.out, written, "energy_j.snn_arch", "pareto_energy_arch.png", "PSNR against energy (arch model)")
    plot_pareto_ratio(records, a.out, written)
    plot_latency(records, a.out, written)
    plot_t_temp(records, a.out, written)
    stacked(records, a.out, written, "energy_j.snn_arch.per_component", "energy_per_component.png", "SNN energy per component (arch model)")
    stacked(records, a.out, written, "energy_j.snn_arch.per_layer", "energy_per_layer.png", "SNN energy per layer (arch model)")
    plot_snn_vs_ann(records, a.out, written)
    plot_energy_breakdown(records, a.out, written)
    plot_break_even(records, a.out, written)
    plot_dataflow_grid(records, a.out, written)
    plot_sensitivity(records, a.out, written)
    plot_fidelity(ladder, a.out, written)
    plot_ladder_rungs(ladder, a.out, written)
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
