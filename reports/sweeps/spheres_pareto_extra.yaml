# Two additions to spheres_pareto (same out folder, same test view 0, same model):
# the high-T end of the frontier, deterministic coding, 16-bit weights.
#   spikenerf sweep --spec reports/sweeps/spheres_pareto_extra.yaml --out reports/sweeps/spheres_pareto
name: spheres_pareto_extra
scenes:
  - {name: spheres, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [512]
t_temp: [0, 16]
coding: [deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [golden]
lambda: max
occupancy: "on"
early_stop: "on"
seed: 0
