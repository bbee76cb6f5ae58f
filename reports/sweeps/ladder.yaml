# The fidelity ladder: one design point through golden, systemc and rtl on a crop, so each
# simulator's speed sits next to its cycle and energy error against rtl.
name: ladder
scenes:
  - {name: spheres32, data: data/spheres32, ann: workloads/models/tiny.safetensors}
split: test
views: "0"
crop: "8,8,16,16"
T: [32, 64]
t_temp: [0, 16]
coding: [poisson]
weight_bits: [16]
arch: [default]
backend: [golden, systemc, rtl]
compare_golden: true
occupancy: auto
early_stop: "off"
