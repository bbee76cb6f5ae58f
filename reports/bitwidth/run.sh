#!/usr/bin/env bash
# Bit-width sweep (issue 5, acceptance 2): convert MODEL, compile it at
# weight_bits ∈ {4,6,8,10,12,16} (vmem_bits 32), render the same views with golden, and compare
# with the float SNN (reference backend) at the same T, T_temp and seed.
# Usage (from the repository root):
#   reports/bitwidth/run.sh BIN NAME MODEL RES SPLIT VIEWS T
#   e.g. reports/bitwidth/run.sh build-e/cli/spikenerf spheres workloads/models/spheres.safetensors 100 test 0-1 64
# BIN must be a binary built in one piece from the current tree: the earlier default,
# build-d/cli/spikenerf, linked a reference_backend.o compiled before a ReferenceOptions change
# with a cmd_render.o compiled after it, and aborted with "free(): invalid pointer".
# Results go to reports/bitwidth/NAME/.
set -euo pipefail
BIN=$1 NAME=$2 MODEL=$3 RES=$4 SPLIT=$5 VIEWS=$6 T=$7
W=${WORK:-/tmp/spikenerf_bitwidth}
OUT=reports/bitwidth/$NAME
mkdir -p "$W" "$OUT/runs"
DATA="$W/spheres$RES"
[ -d "$DATA" ] || "$BIN" scene --name spheres --out "$DATA" --res "$RES"
"$BIN" convert --model "$MODEL" --data "$DATA" --out "$W/$NAME.snn" --T "$T" --t-temp "$T" --seed 1
common=(--data "$DATA" --split "$SPLIT" --views "$VIEWS" --ann "$MODEL" --no-images --quiet --threads 2)
"$BIN" render --backend reference --model "$W/$NAME.snn" "${common[@]}" --report "$OUT/runs/reference.json"
for wb in 4 6 8 10 12 16; do
  "$BIN" compile --snn "$W/$NAME.snn" --arch default --out "$W/${NAME}_w$wb.snp" --weight-bits "$wb" --vmem-bits 32 \
    --dump-after quantize > "$OUT/runs/quantize_w$wb.txt"
  "$BIN" render --backend golden --program "$W/${NAME}_w$wb.snp" "${common[@]}" --report "$OUT/runs/golden_w$wb.json"
done
python3 reports/bitwidth/summarize.py "$OUT" "$MODEL" "spheres ${RES}x${RES}" "$SPLIT" "$VIEWS" "$T" "$*"
