# ANN baseline of equal area to `large` (issue 14, iso-area pair): large's SRAM capacity
# (16 × 128 KiB weights, 16 × 32 KiB vmem) at 22 nm and 1 GHz, and large's logic area spent
# on a 40 × 48 int16 MAC array: `spikenerf area --arch ann_large` = 4.047 mm² against
# `--arch large` 4.049 mm² (tests/sim_systemc/test_energy_arch.cpp checks |Δ| < 2%). Both
# SRAMs are 2 × 512 bits wide so that they feed the array's 48 columns and 40 rows every cycle.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_large
kind: ann
tech_node: 22nm
clock: 1 GHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 2 MiB, width_bits: 512, banks: 2, ports: 1}
vmem_sram: {size: 512 KiB, width_bits: 512, banks: 2, ports: 2}
mac_array: {rows: 40, cols: 48}
