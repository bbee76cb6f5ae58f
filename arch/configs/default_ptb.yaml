# `default` with time_batched and parallel steps (issue 14; docs/architecture.md, "Parallel
# steps"): a layer runs 16 steps × 4 samples at a time (the spheres T = 32 programs stop at
# T_temp = 16, so a window is one ETS phase); each lane has 16 adders (P = W, one per window
# slot, as Parallel Time Batching), so a row's adds for one sample's 16 steps land in one cycle,
# and 4 neuron-update units (Pu = B, one per sample of a step), so a step's 4 updates take one
# cycle; no cycle chains two dependent updates. The spike FIFO holds one cycle's spikes
# (lanes × Pu = 64 needed; 256 kept: 512 saved 386 cycles of 1.05 M); the spike buffer 16 steps of the packet's vectors.
name: default_ptb
kind: snn
tech_node: 45nm
clock: 500 MHz
bit_widths: {weight_bits: 16, vmem_bits: 32}
cores: 4
lanes_per_core: 16
weight_sram: {size: 64 KiB, width_bits: 128, banks: 2, ports: 1}
vmem_sram: {size: 32 KiB, width_bits: 256, banks: 2, ports: 2}
spike_fifo: {depth: 256}
packet: {samples: 1024}
router: {topology: ring, hop_cycles: 1}
encoder: {lanes: 16}
ets: {lanes: 1}
dataflow: time_batched
time_batch: {time_window: 16, sample_batch: 4, psum_entries: 64, spike_buffer: 4 MiB, parallel_steps: 16, update_units: 4}
