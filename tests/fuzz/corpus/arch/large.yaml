# SNPU large: 16 cores × 32 AC lanes on a 4×4 mesh, 22 nm, 1 GHz.
# Units: sizes "<n> B|KiB|MiB|GiB", clock "<x> Hz|kHz|MHz|GHz"; counts are plain integers.
name: large
kind: snn
tech_node: 22nm
clock: 1 GHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 16
lanes_per_core: 32
weight_sram: {size: 128 KiB, width_bits: 256, banks: 2, ports: 1}
vmem_sram: {size: 32 KiB, width_bits: 512, banks: 2, ports: 2}
spike_fifo: {depth: 64}
packet: {samples: 2048}
router: {topology: mesh, hop_cycles: 1}
encoder: {lanes: 64}
ets: {lanes: 4}
