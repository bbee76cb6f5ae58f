#!/usr/bin/env bash
# Scene-adaptive work (issue 8, acceptance 2): the same SNN design point rendered with the
# occupancy grid and early ray termination each off and on. Every render also runs the ANN
# baseline with the same options (--ann), so the savings are reported for both.
# Usage (from the repository root):
#   reports/occupancy/run.sh [BIN] [VIEWS] [T]
# Environment: DATA (dataset folder, generated if absent), MODEL, WORK, BACKEND (golden|reference).
set -euo pipefail
BIN=${1:-build/cli/spikenerf}
VIEWS=${2:-0-2}
T=${3:-64}
MODEL=${MODEL:-workloads/models/spheres.safetensors}
DATA=${DATA:-data/spheres100}
BACKEND=${BACKEND:-golden}
W=${WORK:-/tmp/spikenerf_occupancy}
OUT=${OUT:-reports/occupancy}
mkdir -p "$W" "$OUT/runs"
# Every row uses one snapshot of the model, even if the file is replaced during the run.
[ -s "$W/model.safetensors" ] || cp "$MODEL" "$W/model.safetensors"
SRC_MODEL=$MODEL
MODEL=$W/model.safetensors
[ -d "$DATA" ] || "$BIN" scene --name spheres --out "$DATA" --res 100
"$BIN" convert --model "$MODEL" --data "$DATA" --out "$W/spheres.snn" --T "$T" --t-temp "$T" --seed 0
if [ "$BACKEND" = golden ]; then
  "$BIN" compile --snn "$W/spheres.snn" --arch default --out "$W/spheres.snp"
  net=(--program "$W/spheres.snp")
else
  net=(--model "$W/spheres.snn")
fi
# Both-off first (the reference), then the cheap grid rows, then early stop alone (slow: no grid).
for cfg in off:off on:off on:on off:on; do
  occ=${cfg%:*} es=${cfg#*:}
  rep="$OUT/runs/occ_${occ}_early_${es}.json"
  [ -s "$rep" ] && [ -z "${FORCE:-}" ] && continue  # finished (delete it or set FORCE=1 to redo)
  "$BIN" render --backend "$BACKEND" "${net[@]}" --ann "$MODEL" --data "$DATA" --split test --views "$VIEWS" \
      --occupancy "$occ" --early-stop "$es" --threads 2 --no-images --quiet \
      --report "$rep"
done
python3 reports/occupancy/summarize.py "$OUT" "$MODEL" "$SRC_MODEL"
