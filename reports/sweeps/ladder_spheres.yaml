# The fidelity ladder of docs/reports.md on the shipped spheres model: one design point (the
# demo's T=256, T_temp=16, Poisson) on one 4x4 crop of test view 0, through every rung.
# The reference backend runs the hardware ETS rule (ets: tau) so every SNN rung stops the same
# samples by the same rule. rtl is slow (about 1-2 min for this crop), hence the crop.
#   spikenerf scene --name spheres --out data/spheres100 --res 100
#   spikenerf sweep --spec reports/sweeps/ladder_spheres.yaml --out reports/reference/ladder
#   spikenerf report --in reports/reference/ladder --out reports/reference/ladder/report
name: ladder_spheres
scenes:
  - {name: spheres, data: data/spheres100, ann: workloads/models/spheres.safetensors}
split: test
views: "0"
crop: "48,48,4,4"
T: [256]
t_temp: [16]
coding: [poisson]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [ann, reference, golden, systemc, rtl]
ets: tau
compare_golden: true
occupancy: auto
early_stop: "off"
seed: 0
