#!/usr/bin/env bash
# Bit-width sweep (issue 5, acceptance 2): compile the converted tiny model at
# weight_bits ∈ {4,6,8,10,12,16} (vmem_bits 32), render the same views with golden, and compare
# with the float SNN (reference backend) at the same T, T_temp and seed.
# Usage: reports/bitwidth/run.sh [BIN] [VIEWS] [T]   (from the repository root)
set -euo pipefail
BIN=${1:-build-d/cli/spikenerf}
VIEWS=${2:-0-3}
T=${3:-64}
W=${WORK:-/tmp/spikenerf_bitwidth}
OUT=reports/bitwidth
mkdir -p "$W" "$OUT/runs"
MODEL=workloads/models/tiny.safetensors
[ -d "$W/spheres32" ] || "$BIN" scene --name spheres --out "$W/spheres32" --res 32
"$BIN" convert --model "$MODEL" --data "$W/spheres32" --out "$W/tiny.snn" --T "$T" --t-temp "$T" --seed 1
common=(--data "$W/spheres32" --split val --views "$VIEWS" --ann "$MODEL" --no-images --quiet)
# (The reference render currently aborts with a double free after writing its report; the
# report is complete, so it is used when present.)
for try in 1 2 3; do
  rm -f "$OUT/runs/reference.json"
  "$BIN" render --backend reference --model "$W/tiny.snn" "${common[@]}" --threads 1 --report "$OUT/runs/reference.json" ||
    true
  [ -s "$OUT/runs/reference.json" ] && break
done
for wb in 4 6 8 10 12 16; do
  "$BIN" compile --snn "$W/tiny.snn" --arch default --out "$W/tiny_w$wb.snp" --weight-bits "$wb" --vmem-bits 32 \
    --dump-after quantize > "$OUT/runs/quantize_w$wb.txt"
  "$BIN" render --backend golden --program "$W/tiny_w$wb.snp" "${common[@]}" --report "$OUT/runs/golden_w$wb.json"
done
python3 "$OUT/summarize.py" "$OUT" "$VIEWS" "$T"
