// A core's spike FIFO (docs/architecture.md, v1.1 "Spike FIFO"): at the end of a chunk the
// core pushes its f_k spikes (neuron indices) in one cycle; the router pops one per cycle.
// The ring is MaxD entries (a power of two); depth_i <= MaxD is the spec's D, the admission
// limit: a push of f fits iff count - pop + f <= D.
module snpu_spike_fifo #(
  parameter int MaxD   = 32,
  parameter int NLanes = 4,
  localparam int Dw = $clog2(MaxD)
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic [15:0]             depth_i,
  input  logic                    push_i,
  input  logic [NLanes-1:0]       push_fire_i,   // lanes whose neuron fired
  input  logic [NLanes-1:0][15:0] push_idx_i,    // their neuron indices
  output logic                    fits_o,        // the push_fire_i spikes fit this cycle
  output logic [15:0]             count_o,
  output logic                    pop_o,         // the router takes the head this cycle
  output logic [15:0]             head_o
);

  logic [15:0]   mem_q [MaxD];
  logic [15:0]   mem_d [MaxD];
  logic [Dw-1:0] rptr_q, rptr_d, wptr_q, wptr_d;
  logic [15:0]   count_q, count_d;
  logic [15:0]   n_push;
  logic [Dw-1:0] slot;

  // Admission and pop depend only on the offered spikes and the registers (no loop through
  // the core's sequencer, which reads fits_o and drives push_i).
  always_comb begin
    n_push = '0;
    for (int n = 0; n < NLanes; n++) n_push = n_push + 16'(push_fire_i[n]);
  end
  assign pop_o  = count_q != 16'd0;
  assign fits_o = 32'(count_q) - 32'(pop_o) + 32'(n_push) <= 32'(depth_i);

  always_comb begin
    for (int s = 0; s < MaxD; s++) mem_d[s] = mem_q[s];
    slot = wptr_q;
    if (push_i) begin
      for (int n = 0; n < NLanes; n++) begin
        if (push_fire_i[n]) begin
          mem_d[slot] = push_idx_i[n];
          slot = slot + 1'b1;
        end
      end
    end
    wptr_d  = push_i ? slot : wptr_q;
    rptr_d  = rptr_q + Dw'(pop_o);
    count_d = count_q - 16'(pop_o) + (push_i ? n_push : 16'd0);
  end

  for (genvar s = 0; s < MaxD; s++) begin : g_slot
    always_ff @(posedge clk_i) mem_q[s] <= mem_d[s];
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rptr_q  <= '0;
      wptr_q  <= '0;
      count_q <= '0;
    end else begin
      rptr_q  <= rptr_d;
      wptr_q  <= wptr_d;
      count_q <= count_d;
    end
  end

  assign count_o = count_q;
  assign head_o  = mem_q[rptr_q];

`ifndef SYNTHESIS
  // The core pushes only what fits (the fifo_full stall of the cycle model).
  always @(posedge clk_i) begin
    if (push_i && !fits_o) $error("snpu_spike_fifo: push that does not fit");
  end
`endif

endmodule
