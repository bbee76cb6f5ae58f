# spheres_pareto at 8-bit weights (same out folder, view 0, model and options), for T up to 96:
# enough to show what 8 bits cost (1.6-2.4 dB at every T/T_temp here; with T_temp = 8 the
# hardware ETS rule stops 78-86% of the samples, surfaces included). Higher T at 8 bits
# was left out to stay in the CPU budget.
#   spikenerf sweep --spec reports/sweeps/spheres_pareto_w8.yaml --out reports/sweeps/spheres_pareto
name: spheres_pareto
scenes:
  - {name: spheres, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [64, 96]
t_temp: [0, 8, 16]
coding: [poisson, deterministic]
weight_bits: [8]
vmem_bits: [32]
arch: [default]
backend: [golden]
lambda: max
occupancy: "on"
early_stop: "on"
seed: 0
