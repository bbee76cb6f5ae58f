# ANN baseline of equal area to `large_ptb` (issue 14, iso-area pair), built as ann_large:
# large_ptb's SRAM capacity (16 × 128 KiB weights, 16 × 32 KiB vmem) at 22 nm and 1 GHz, and
# large_ptb's logic area (AC lanes with 16 adders and 4 update units each, encoder, FIFOs,
# router, ETS) spent on a 54 × 64 int16 MAC array: `spikenerf area --arch ann_large_ptb` =
# 4.461 mm² against `--arch large_ptb` 4.455 mm² (tests/sim_systemc/test_energy_arch.cpp checks
# |Δ| < 2%). 64 columns = the 2 × 512-bit weight SRAM's 64 weights per cycle and half a
# 128-wide layer; 54 rows × 16 bits fit the 2 × 512-bit activation SRAM's row, so no beat waits.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_large_ptb
kind: ann
tech_node: 22nm
clock: 1 GHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 2 MiB, width_bits: 512, banks: 2, ports: 1}
vmem_sram: {size: 512 KiB, width_bits: 512, banks: 2, ports: 2}
mac_array: {rows: 54, cols: 64}
