#!/bin/bash
# Issue 14 acceptance 1 and 2: golden renders of spheres test view 0 (100x100, occupancy on)
# with the dataflow model's W x B grid, one per (model, conversion, T, ETS, arch) point, into
# reports/energy/in (the inputs of `spikenerf report --in reports/energy/in --out reports/energy/report`).
# Finished points are kept (delete in/X.json or FORCE=1). Usage: reports/energy/sweep.sh [POINT...]
# with POINT one of the names in the table below (default: all).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${BIN:-$ROOT/build/cli/spikenerf}
WORK=${WORK:-/tmp/spikenerf_energy_sweep}
DATA=${DATA:-$WORK/spheres100}
IN=$ROOT/reports/energy/in
THREADS=${THREADS:-2}
G="--dataflow-windows 1,2,4,8,16,32,64 --dataflow-batches 1,2,4,8,16"
M=$ROOT/workloads/models
mkdir -p "$WORK" "$IN"
[ -s "$DATA/transforms_test.json" ] || "$BIN" scene --name spheres --out "$DATA" --res 100 > "$WORK/scene.log"
# name | ANN model | convert flags | arch [| ANN arch, default the iso-area partner `iso`]
POINTS=(
  "golden_default_qcfs32_T128_ets32|spheres_qcfs32|--T 128 --t-temp 32 --coding deterministic --seed 0|default"
  "golden_large_qcfs32_T128_ets32|spheres_qcfs32|--T 128 --t-temp 32 --coding deterministic --seed 0|large"
  "golden_default_qcfs32_T112_ets32|spheres_qcfs32|--T 112 --t-temp 32 --coding deterministic --seed 0|default"
  "golden_large_qcfs32_T112_ets32|spheres_qcfs32|--T 112 --t-temp 32 --coding deterministic --seed 0|large"
  "golden_default_T256|spheres|--T 256 --t-temp 16|default"
  "golden_large_T256|spheres|--T 256 --t-temp 16|large"
  "golden_default_qcfs32|spheres_qcfs32|--T 32 --coding deterministic --seed 0|default"
  "golden_large_qcfs32|spheres_qcfs32|--T 32 --coding deterministic --seed 0|large"
  "golden_default_qcfs32p99_T128_ets32|spheres_qcfs32_p99|--T 128 --t-temp 32 --coding deterministic --seed 0|default"
  "golden_default_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|default"
  "golden_large_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|large"
  "golden_default_tandem_T32_ets16|spheres_qcfs32_tandem|--T 32 --t-temp 16 --coding deterministic --seed 0|default"
  "golden_large_tandem_T32_ets16|spheres_qcfs32_tandem|--T 32 --t-temp 16 --coding deterministic --seed 0|large"
  # Parallel steps (docs/architecture.md, "Parallel steps"): the best point on default/large +
  # time_batched W 16, B 4, P 16, Pu 4; the ANN is their own iso-area partner (`iso`:
  # ann_default_ptb / ann_large_ptb).
  "golden_default_ptb_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|default_ptb"
  "golden_large_ptb_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|large_ptb"
)
# The measured rows: the demo's crop through systemc, checked bit for bit against golden.
SC_POINTS=(
  "sc_default_crop|spheres|--T 256 --t-temp 16|default"
  "sc_large_crop|spheres|--T 256 --t-temp 16|large"
  "sc_default_crop_tandem_T32_ets16|spheres_qcfs32_tandem|--T 32 --t-temp 16 --coding deterministic --seed 0|default"
  "sc_default_tb_crop_tandem_T32_ets16|spheres_qcfs32_tandem|--T 32 --t-temp 16 --coding deterministic --seed 0|default_tb"
  "sc_default_crop_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|default"
  "sc_default_ptb_crop_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|default_ptb"
  "sc_large_crop_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|large"
  "sc_large_ptb_crop_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|large_ptb"
)
# Acceptance 2 like for like: today's demo point and the best point, the whole 100x100 view
# through systemc (bit-exact against golden), into reports/energy/fullframe (not read by
# `spikenerf report`: the records there are the crop's and the dataflow model's). About 10 min
# for a T = 256 point on `default`, 1-3 min for a parallel-steps one.
FF_POINTS=(
  "ff_default_today|spheres|--T 256 --t-temp 16|default"
  "ff_large_today|spheres|--T 256 --t-temp 16|large"
  "ff_default_ptb_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|default_ptb"
  "ff_large_ptb_tandem_direct3_T32_ets16|spheres_qcfs32_tandem_direct3|--T 32 --t-temp 16 --coding deterministic --seed 0 --input-layer direct|large_ptb"
)
want=("$@")
for p in "${POINTS[@]}" "${SC_POINTS[@]}" "${FF_POINTS[@]}"; do
  IFS='|' read -r name model conv arch ann_arch <<< "$p"
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  out=$IN/$name.json
  [[ $name == ff_* ]] && { mkdir -p "$IN/../fullframe"; out=$IN/../fullframe/$name.json; }
  if [ -s "$out" ] && [ -z "${FORCE:-}" ]; then echo "sweep: $name kept"; continue; fi
  key=$(echo "$model $conv" | md5sum | cut -c1-8)
  snn=$WORK/$key.snn.safetensors prog=$WORK/${name#golden_}.snp
  be=golden flags=(--views 0 --packet-rays 16 --threads "$THREADS" $G)
  if [[ $name == sc_* ]]; then
    prog=$WORK/$name.snp be=systemc flags=(--views 0 --crop 48,48,4,4 --packet-rays 8 --compare-golden)
  elif [[ $name == ff_* ]]; then
    prog=$WORK/$name.snp be=systemc flags=(--views 0 --packet-rays 8 --compare-golden)
  fi
  # shellcheck disable=SC2086
  [ -s "$snn" ] || "$BIN" convert --model "$M/$model.safetensors" --data "$DATA" --out "$snn" $conv --calib-rays 512 \
      > "$WORK/$key.convert.log"
  [ -s "$prog" ] || "$BIN" compile --snn "$snn" --arch "$arch" --out "$prog" > "$prog.compile.log"
  echo "sweep: $name ($(date -u +%H:%M:%S)) ..."
  s0=$(date +%s)
  # shellcheck disable=SC2086
  nice -n 10 "$BIN" render --backend "$be" --program "$prog" --ann "$M/$model.safetensors" --arch "$arch" \
      --ann-arch "${ann_arch:-iso}" --data "$DATA" --split test "${flags[@]}" --report "$out.tmp" --no-images --quiet
  mv "$out.tmp" "$out"
  [[ $name == sc_* || $name == ff_* ]] && { echo "sweep: $name done in $(( $(date +%s) - s0 )) s"; continue; }
  echo "sweep: $name done in $(( $(date +%s) - s0 )) s: $(/usr/bin/python3 -c "import json,sys;j=json.load(open('$out'));d=j['dataflow_model'];print('PSNR',round(j['psnr_db'],3),'ANN',round(j['ann']['psnr_db'],3),'event',round(d['event']['ratio_ann_over_snn'],4),'best',round(d['best']['ratio_ann_over_snn'],4))")"
done
