# ANN baseline of equal area to `default_ptb` (issue 14, iso-area pair), built as ann_default:
# the same weight and activation SRAM capacity as default_ptb's 4 cores (4 × 64 KiB weights,
# 4 × 32 KiB vmem), and default_ptb's logic area (AC lanes with 16 adders and 4 update units
# each, encoder, FIFOs, router, ETS) spent on a 20 × 32 int16 MAC array: `spikenerf area --arch
# ann_default_ptb` = 2.949 mm² against `--arch default_ptb` 2.947 mm²
# (tests/sim_systemc/test_energy_arch.cpp checks |Δ| < 2%). 32 columns (not 16 × 40) so that the
# 2 × 256-bit weight SRAM still feeds a column tile every cycle and the 128-wide layers fill
# whole tiles; the 4 extra rows (samples) reuse each weight over 20 samples.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_default_ptb
kind: ann
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 256 KiB, width_bits: 256, banks: 2, ports: 1}
vmem_sram: {size: 128 KiB, width_bits: 256, banks: 2, ports: 2}
mac_array: {rows: 20, cols: 32}
