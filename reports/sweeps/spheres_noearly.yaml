# spheres_pareto without early ray termination (the grid stays on, for the ANN and the SNN
# alike): the ANN then evaluates every occupied sample along the ray, as in the paper, and the
# SNN's ETS is what stops the samples behind the first surface. Scene name spheres_noearly
# keeps its points apart in the same out folder. Test view 0, full frame.
#   spikenerf sweep --spec reports/sweeps/spheres_noearly.yaml --out reports/sweeps/spheres_pareto
name: spheres_noearly
scenes:
  - {name: spheres_noearly, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [128, 256]
t_temp: [16]
coding: [deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [ann, golden]
lambda: max
occupancy: "on"
early_stop: "off"
seed: 0
