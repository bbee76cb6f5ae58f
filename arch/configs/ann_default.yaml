# ANN baseline of equal area to `default` (issue 14, iso-area pair): the same weight and
# activation SRAM capacity as default's 4 cores (4 × 64 KiB weights, 4 × 32 KiB vmem), and
# default's logic area (AC lanes, encoder, FIFOs, router, ETS) spent on a 16 × 28 int16 MAC
# array: `spikenerf area --arch ann_default` = 2.735 mm² against `--arch default` 2.736 mm²
# (tests/sim_systemc/test_energy_arch.cpp checks |Δ| < 2%). The weight SRAM is 2 × 256 bits
# wide so that it feeds the array's 28 columns every cycle.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_default
kind: ann
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 256 KiB, width_bits: 256, banks: 2, ports: 1}
vmem_sram: {size: 128 KiB, width_bits: 256, banks: 2, ports: 2}
mac_array: {rows: 16, cols: 28}
