# `large` with time_batched and parallel steps, as default_ptb (docs/architecture.md, "Parallel
# steps"): W 16, B 4, P = W = 16 adders and Pu = B = 4 update units per lane; the FIFO holds
# one cycle's spikes (lanes × Pu = 128; 512 as measured), the spike buffer 16 steps of the
# packet's vectors.
name: large_ptb
kind: snn
tech_node: 22nm
clock: 1 GHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 16
lanes_per_core: 32
weight_sram: {size: 128 KiB, width_bits: 256, banks: 2, ports: 1}
vmem_sram: {size: 32 KiB, width_bits: 512, banks: 2, ports: 2}
spike_fifo: {depth: 512}
packet: {samples: 2048}
router: {topology: mesh, hop_cycles: 1}
encoder: {lanes: 64}
ets: {lanes: 4}
dataflow: time_batched
time_batch: {time_window: 16, sample_batch: 4, psum_entries: 64, spike_buffer: 8 MiB, parallel_steps: 16, update_units: 4}
