# `default` with the time-batched reuse dataflow (issue 14; docs/architecture.md, "Dataflows"):
# a layer runs 4 steps × 8 samples at a time; each lane has 32 psum registers (W·B) and the
# spike buffer holds 4 steps of the packet's spike vectors.
name: default_tb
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
dataflow: time_batched
time_batch: {time_window: 4, sample_batch: 8, psum_entries: 32, spike_buffer: 512 KiB}
