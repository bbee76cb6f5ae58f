# For one comparison only (reports/energy/README.md, "Area: the buffers now charged"): an ANN
# whose area equals the *run* area of the best SNN point on `large_ptb` (tandem_direct3 T 32,
# T_temp 16, direct; `area_mm2.snn.total` of the render report: 16.04 mm², 3.6× ann_large_ptb),
# not an iso-area pair of the spec. As ann_default_ptb_runarea: the extra area goes to the MAC
# array (the ANN has no use for the SNN's buffers), 363 × 128 int16, with large_ptb's SRAM
# capacity, both SRAMs at least as wide as one array column / row per cycle (2 × 1024 bits of
# weights; 2 × 4096 bits of activations, the power of two that holds a 363-sample row):
# `spikenerf area --arch ann_large_ptb_runarea` = 16.04 mm² (−0.003%).
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_large_ptb_runarea
kind: ann
tech_node: 22nm
clock: 1 GHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 2 MiB, width_bits: 1024, banks: 2, ports: 1}
vmem_sram: {size: 512 KiB, width_bits: 4096, banks: 2, ports: 2}
mac_array: {rows: 363, cols: 128}
