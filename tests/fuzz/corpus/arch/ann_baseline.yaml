# ANN baseline: a 16×16 int16 MAC array with the same memories as `default`, so that SNN/ANN
# energy includes data movement. vmem_sram holds the activations here.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: ann_baseline
kind: ann
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
weight_sram: {size: 256 KiB, width_bits: 128, banks: 2, ports: 1}
vmem_sram: {size: 128 KiB, width_bits: 256, banks: 2, ports: 2}
mac_array: {rows: 16, cols: 16}
