# PSNR and energy against T and T_temp on spheres (tiny model, 32x32 dataset), reference and
# golden, plus the ANN baseline. Regenerate the dataset first:
#   spikenerf scene --name spheres --out data/spheres32 --res 32
# then: spikenerf sweep --spec reports/sweeps/spheres_T.yaml --out reports/out/spheres_T
#       spikenerf report --in reports/out/spheres_T --out reports/out/spheres_T/report
name: spheres_T
scenes:
  - {name: spheres32, data: data/spheres32, ann: workloads/models/tiny.safetensors}
split: test
views: "0-3"
T: [8, 16, 32, 64, 128, 256]
t_temp: [0, 8, 16, 32]
coding: [poisson, deterministic]
weight_bits: [16]
vmem_bits: [32]
arch: [default]
backend: [ann, reference, golden]
lambda: max
occupancy: auto
early_stop: "off"
seed: 0
