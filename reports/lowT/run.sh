#!/usr/bin/env bash
# Fewer time steps (issue 13): PSNR against ground truth and the paper-model energy ratio for
# T in $TS x {paper conversion, bias shift, QCFS models} x {deterministic, poisson} coding,
# reference backend (float64, precise decoding, no ETS), under the paper protocol (every
# sample, no occupancy skipping, no early stop) and ours (occupancy grid + early stop).
# Every row converts the model for its own T (the bias shift and the QCFS V_th/2 start are tied
# to the T they were converted for). Finished rows are kept (delete runs/X.json or FORCE=1).
# Usage (from the repository root):
#   reports/lowT/run.sh [BIN]
# Environment: DATA (spheres 100x100, generated if absent), DOWNSCALE, SPLIT, VIEWS, CROP, TS,
#   CODINGS, PROTOCOLS, FLOAT, QCFS ("name=model ..."), INPUT_LAYERS ("spiking direct": the
#   direct-input first layer, issue 13; method name + "-direct"), ETS ("off on": on converts
#   with --t-temp T/2, method name + "-ets"), NEURONS ("if signed": signed converts with
#   --neuron signed, method name + "-signed"), WORK, OUT.
set -euo pipefail
BIN=${1:-build/cli/spikenerf}
DATA=${DATA:-data/spheres100}
VIEWS=${VIEWS:-0}
CROP=${CROP:-38,38,8,8}
TS=${TS:-"4 8 16 32 64 128 256"}
CODINGS=${CODINGS:-"deterministic poisson"}
PROTOCOLS=${PROTOCOLS:-"paper ours"}
DOWNSCALE=${DOWNSCALE:-1}
SPLIT=${SPLIT:-test}
INPUT_LAYERS=${INPUT_LAYERS:-spiking}
ETS=${ETS:-off}
NEURONS=${NEURONS:-if}
FLOAT=${FLOAT:-workloads/models/spheres.safetensors}
QCFS=${QCFS:-"qcfs16=workloads/models/spheres_qcfs16.safetensors qcfs8=workloads/models/spheres_qcfs8.safetensors"}
W=${WORK:-/tmp/spikenerf_lowT}
OUT=${OUT:-reports/lowT}
mkdir -p "$W" "$OUT/runs"
[ -d "$DATA" ] || "$BIN" scene --name spheres --out "$DATA" --res 100
methods="paper=$FLOAT shift=$FLOAT $QCFS"
for T in $TS; do
  for mm in $methods; do
    base=${mm%%=*} model=${mm#*=}
    [ -s "$model" ] || { echo "skip $base: no $model"; continue; }
    for il in $INPUT_LAYERS; do
      for ets in $ETS; do
       for neuron in $NEURONS; do
        name=$base
        [ "$il" = direct ] && name="$name-direct"
        tt=$T
        [ "$ets" = on ] && { name="$name-ets"; tt=$(( T > 1 ? T / 2 : 1 )); }
        [ "$neuron" = signed ] && name="$name-signed"
        for coding in $CODINGS; do
          snn="$W/${name}_T${T}_${coding}.snn"
          extra=(--input-layer "$il" --t-temp "$tt" --neuron "$neuron")
          [ "$base" = shift ] && extra+=(--bias-shift)
          for proto in $PROTOCOLS; do
            rep="$OUT/runs/${name}_T${T}_${coding}_${proto}.json"
            [ -s "$rep" ] && [ -z "${FORCE:-}" ] && continue
            [ -s "$snn" ] || "$BIN" convert --model "$model" --data "$DATA" --downscale "$DOWNSCALE" --out "$snn" \
                --T "$T" --coding "$coding" --seed 0 "${extra[@]}" > "$W/convert.log"
            if [ "$proto" = paper ]; then opts=(--occupancy off --early-stop off); else opts=(--occupancy on --early-stop on); fi
            echo "$name T=$T $coding $proto"
            nice "$BIN" render --backend reference --model "$snn" --ann "$model" --data "$DATA" --downscale "$DOWNSCALE" \
                --split "$SPLIT" --views "$VIEWS" --crop "$CROP" "${opts[@]}" --threads 2 --no-images --quiet \
                --report "$rep.tmp.json"
            mv "$rep.tmp.json" "$rep"
          done
        done
       done
      done
    done
  done
done
/usr/bin/python3 reports/lowT/summarize.py "$OUT" "$FLOAT"
