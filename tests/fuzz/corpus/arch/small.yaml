# SNPU small: one core × 8 AC lanes, single-ported vmem (read-modify-write takes 2 cycles).
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: small
kind: snn
tech_node: 45nm
clock: 200 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 1
lanes_per_core: 8
weight_sram: {size: 32 KiB, width_bits: 64, banks: 1, ports: 1}
vmem_sram: {size: 8 KiB, width_bits: 64, banks: 1, ports: 1}
spike_fifo: {depth: 8}
packet: {samples: 256}
router: {topology: crossbar, hop_cycles: 1}
encoder: {lanes: 4}
ets: {lanes: 1}
