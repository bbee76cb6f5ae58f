# Two additions to spheres_pareto (same out folder, test view 0, model and options): T between
# 128 (1.05 dB loss) and 256 (0.09 dB loss), where the frontier crosses the 0.3 dB budget;
# deterministic coding (the better coding at every T here), 16-bit weights, T_temp = 16.
#   spikenerf sweep --spec reports/sweeps/spheres_pareto_extra.yaml --out reports/sweeps/spheres_pareto
name: spheres_pareto_extra
scenes:
  - {name: spheres, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
T: [160, 192]
t_temp: [16]
coding: [deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [golden]
lambda: max
occupancy: "on"
early_stop: "on"
seed: 0
