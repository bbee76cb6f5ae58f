# For one comparison only (reports/energy/README.md, "Area: the buffers now charged"): an ANN
# whose area equals the *run* area of the best SNN point on `default_ptb` (tandem_direct3 T 32,
# T_temp 16, direct; spec + its program's buffers, `area_mm2.snn.total` of the render report:
# 26.30 mm², 8.9× ann_default_ptb), not an iso-area pair of the spec. The ANN needs no spike or
# input buffer (its activation SRAM holds its inputs and there is no off-chip traffic in the
# model, so more SRAM would only leak), so the extra area goes where it buys time: the MAC
# array, 168 × 128 int16 (128 columns = the widest layer, so no column tile is split; 168 rows
# of samples), with default_ptb's SRAM capacity, both SRAMs at least as wide as one array
# column / row per cycle (2 × 1024 bits of weights; 2 × 2048 bits of activations, the power of
# two that holds a 168-sample row): `spikenerf area --arch ann_default_ptb_runarea` = 26.36 mm²
# (+0.2%).
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_default_ptb_runarea
kind: ann
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 256 KiB, width_bits: 1024, banks: 2, ports: 1}
vmem_sram: {size: 128 KiB, width_bits: 2048, banks: 2, ports: 2}
mac_array: {rows: 168, cols: 128}
