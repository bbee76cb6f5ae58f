# The paper's setting: no occupancy grid and no early ray termination, for the ANN and the SNN
# alike, so ETS is the only thing that skips empty space (the paper's ANN evaluates every
# sample). Scene name spheres_nogrid keeps its points apart from spheres_pareto's in the same
# out folder. Test view 0, full frame.
#   spikenerf sweep --spec reports/sweeps/spheres_nogrid.yaml --out reports/sweeps/spheres_pareto
name: spheres_nogrid
scenes:
  - {name: spheres_nogrid, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [256]
t_temp: [16]
coding: [deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [ann, golden]
lambda: max
occupancy: "off"
early_stop: "off"
seed: 0
