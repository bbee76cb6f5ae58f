#!/usr/bin/env bash
# Golden vs the float reference SNN (issue 5, acceptance 1): 16-bit weights, 32-bit vmem, the
# same T, T_temp, coding and seed, the same views, the ANN's occupancy grid for both.
# Config "noets": T = T_temp = 256. Config "ets": T = 256, T_temp = 56 with the hardware ETS rule
# (reference --ets tau, the rule golden's ETS instruction implements).
# Usage (from the repository root): reports/golden/run.sh BIN MODEL VIEWS
#   e.g. reports/golden/run.sh build-e/cli/spikenerf workloads/models/spheres.safetensors 0-3
set -euo pipefail
BIN=$1 MODEL=$2 VIEWS=$3
W=${WORK:-/tmp/spikenerf_golden}
OUT=reports/golden
mkdir -p "$W" "$OUT/runs"
DATA="$W/spheres100"
[ -d "$DATA" ] || "$BIN" scene --name spheres --out "$DATA" --res 100
common=(--data "$DATA" --split test --views "$VIEWS" --ann "$MODEL" --threads 2 --no-images --quiet)
for cfg in noets:256 ets:56; do
  name=${cfg%%:*} tt=${cfg##*:}
  "$BIN" convert --model "$MODEL" --data "$DATA" --out "$W/$name.snn" --T 256 --t-temp "$tt" --seed 1 > "$OUT/runs/convert_$name.txt"
  "$BIN" compile --snn "$W/$name.snn" --arch default --out "$W/$name.snp" --weight-bits 16 --vmem-bits 32 2> "$OUT/runs/compile_$name.txt"
  "$BIN" render --backend reference --ets tau --model "$W/$name.snn" "${common[@]}" --report "$OUT/runs/reference_$name.json"
  "$BIN" render --backend golden --program "$W/$name.snp" "${common[@]}" --report "$OUT/runs/golden_$name.json"
done
python3 "$OUT/summarize.py" "$OUT" "$MODEL" "$VIEWS" "$*"
