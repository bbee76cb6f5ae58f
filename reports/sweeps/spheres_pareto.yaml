# Acceptance 3 of issue 8: PSNR against the paper-model energy ratio on spheres (the shipped
# 100x100 model), golden fixed point, with the occupancy grid and early ray termination on for
# the SNN and its ANN baseline alike. Test view 0, full 100x100 frame (the CPU budget).
#   spikenerf scene --name spheres --out data/spheres100 --res 100
#   spikenerf sweep --spec reports/sweeps/spheres_pareto.yaml --out reports/sweeps/spheres_pareto
#   spikenerf report --in reports/sweeps/spheres_pareto --out reports/sweeps/spheres_pareto/report
name: spheres_pareto
scenes:
  - {name: spheres, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [64, 96, 128, 256]
t_temp: [0, 8, 16]
coding: [poisson, deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [ann, golden]
lambda: max
occupancy: "on"
early_stop: "on"
seed: 0
