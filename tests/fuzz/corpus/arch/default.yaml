# SNPU default: 4 cores × 16 AC lanes, 45 nm, 500 MHz.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
# Cycle model: docs/architecture.md, "Cycle model".
name: default
kind: snn
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 4
lanes_per_core: 16
weight_sram: {size: 64 KiB, width_bits: 128, banks: 2, ports: 1}
vmem_sram: {size: 32 KiB, width_bits: 256, banks: 2, ports: 2}
spike_fifo: {depth: 32}
packet: {samples: 1024}
router: {topology: ring, hop_cycles: 1}
encoder: {lanes: 16}
ets: {lanes: 1}
