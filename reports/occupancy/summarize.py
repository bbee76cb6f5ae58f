#!/usr/bin/env python3
"""Summarise reports/occupancy/runs/*.json (render reports, docs/reports.md) into
occupancy.json and a Markdown table on stdout. The reference row is occupancy off, early
ray termination off: every generated sample reaches the accelerator."""
import hashlib
import json
import os
import sys

out, model = sys.argv[1], sys.argv[2]
model_name = sys.argv[3] if len(sys.argv) > 3 else model  # the path the snapshot was taken from
runs = os.path.join(out, "runs")


def load(occ, es):
    return json.load(open(os.path.join(runs, "occ_%s_early_%s.json" % (occ, es))))


base = load("off", "off")
rows = []
for occ, es in (("off", "off"), ("on", "off"), ("off", "on"), ("on", "on")):
    if not os.path.exists(os.path.join(runs, "occ_%s_early_%s.json" % (occ, es))):
        continue
    r = load(occ, es)
    s = r["samples"]
    ann = r.get("ann", {})
    row = {
        "occupancy": occ, "early_stop": es,
        "psnr_db": r["psnr_db"], "delta_psnr_db": r["psnr_db"] - base["psnr_db"],
        "ann_psnr_db": ann.get("psnr_db"),
        "ann_delta_psnr_db": (ann["psnr_db"] - base["ann"]["psnr_db"]) if ann else None,
        "psnr_vs_ann_db": r.get("psnr_vs_ann_db"),
        "samples_total": s["total"], "samples_evaluated": s["evaluated"],
        "skipped_occupancy": s["skipped_occupancy"], "skipped_early": s["skipped_early"],
        "samples_saved_fraction": 1 - s["evaluated"] / base["samples"]["evaluated"],
        "ann_samples_evaluated": ann.get("samples_evaluated"),
        "ac": r["ops"]["ac"], "ac_saved_fraction": 1 - r["ops"]["ac"] / base["ops"]["ac"],
        "mac_ann": r["ops"]["mac_ann"], "energy_ratio_paper": r.get("energy_ratio_paper"),
        "wall_s": r["wall_s"],
    }
    rows.append(row)
on = next(r for r in rows if r["occupancy"] == "on" and r["early_stop"] == "on")
res = {
    "what": "occupancy grid and early ray termination, each off/on, same SNN design point (issue 8, acceptance 2)",
    "model": model_name, "model_sha256": hashlib.sha256(open(model, "rb").read()).hexdigest(),
    "scene": base["scene"], "split": base["split"], "views": base["views"], "crop": base["crop"],
    "backend": base["backend"], "T": base.get("T"), "t_temp": base.get("t_temp"), "coding": base.get("coding"),
    "seed": base.get("seed"), "tau": base["options"]["tau"], "march_chunk": base["options"]["march_chunk"],
    "rows": rows,
    "verdict": {
        "psnr_loss_db": -on["delta_psnr_db"], "loss_within_0.1_db": -on["delta_psnr_db"] <= 0.1,
        "samples_saved_fraction": on["samples_saved_fraction"], "samples_saved_at_least_50pct": on["samples_saved_fraction"] >= 0.5,
        "ac_saved_fraction": on["ac_saved_fraction"],
    },
}
with open(os.path.join(out, "occupancy.json"), "w") as f:
    json.dump(res, f, indent=2)
    f.write("\n")
print("| occupancy | early stop | SNN PSNR (dB) | Δ vs off/off (dB) | ANN PSNR (dB) | ANN Δ (dB) | samples to the accelerator | saved | ACs | ACs saved | paper ratio |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| %s | %s | %.3f | %+.3f | %.3f | %+.3f | %d of %d | %.1f%% | %.3e | %.1f%% | %.3f |" % (
        r["occupancy"], r["early_stop"], r["psnr_db"], r["delta_psnr_db"], r["ann_psnr_db"], r["ann_delta_psnr_db"],
        r["samples_evaluated"], r["samples_total"], 100 * r["samples_saved_fraction"], r["ac"],
        100 * r["ac_saved_fraction"], r["energy_ratio_paper"]))
v = res["verdict"]
print("\nboth on: loss %.3f dB (<= 0.1: %s), samples saved %.1f%% (>= 50%%: %s), ACs saved %.1f%%; model sha256 %s" % (
    v["psnr_loss_db"], v["loss_within_0.1_db"], 100 * v["samples_saved_fraction"], v["samples_saved_at_least_50pct"],
    100 * v["ac_saved_fraction"], res["model_sha256"]))
