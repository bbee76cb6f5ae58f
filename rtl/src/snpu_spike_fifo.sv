// A core's spike FIFO (docs/architecture.md, v1.1 "Spike FIFO"): at the end of a chunk the
// core pushes its f_k spikes (neuron indices, each with its sign: 1 = a -1 spike of a signed IF
// layer) in one cycle; the router pops one per cycle. An entry is a 16-bit index in the ring
// and its sign in a parallel bit vector (17 bits an entry; the ring's words stay aligned).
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
  input  logic [NLanes-1:0]       push_neg_i,    // and signs (1: -1)
  output logic                    fits_o,        // the push_fire_i spikes fit this cycle
  output logic [15:0]             count_o,
  output logic                    pop_o,         // the router takes the head this cycle
  output logic [15:0]             head_o,
  output logic                    head_neg_o
);

  logic [MaxD*16-1:0] ring_q;   // the ring: entry s at s*16
  logic [MaxD-1:0]    neg_q;    // and entry s's sign at s
  logic [Dw-1:0] rptr_q, wptr_q;
  logic [15:0]   count_q;
  logic [15:0]   n_push;

  // The push writes the fired lanes' indices at wptr, wptr+1, ... (lane order), and their
  // signs into neg_q at the same slots (neg_write); only a push cycle touches the ring.
  function automatic logic [MaxD*16-1:0] ring_write(input logic [MaxD*16-1:0] ring,
                                                   input logic [Dw-1:0] wptr,
                                                   input logic [NLanes-1:0] f,
                                                   input logic [NLanes-1:0][15:0] idx);
    logic [MaxD*16-1:0] r;
    logic [Dw-1:0]      slot;
    r = ring;
    slot = wptr;
    for (int ln = 0; ln < NLanes; ln++) begin
      if (f[ln]) begin
        r[32'(slot) * 16 +: 16] = idx[ln];
        slot = slot + 1'b1;
      end
    end
    return r;
  endfunction
  function automatic logic [MaxD-1:0] neg_write(input logic [MaxD-1:0] negs, input logic [Dw-1:0] wptr,
                                                input logic [NLanes-1:0] f, input logic [NLanes-1:0] neg);
    logic [MaxD-1:0] r;
    logic [Dw-1:0]   slot;
    r = negs;
    slot = wptr;
    for (int ln = 0; ln < NLanes; ln++) begin
      if (f[ln]) begin
        r[slot] = neg[ln];
        slot = slot + 1'b1;
      end
    end
    return r;
  endfunction

  // Admission and pop depend only on the offered spikes and the registers (no loop through
  // the core's sequencer, which reads fits_o and drives push_i).
  assign n_push = 16'($countones(push_fire_i));
  assign pop_o  = count_q != 16'd0;
  assign fits_o = 32'(count_q) - 32'(pop_o) + 32'(n_push) <= 32'(depth_i);

  always_ff @(posedge clk_i) begin
    if (push_i) begin
      ring_q <= ring_write(ring_q, wptr_q, push_fire_i, push_idx_i);
      neg_q  <= neg_write(neg_q, wptr_q, push_fire_i, push_neg_i);
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rptr_q  <= '0;
      wptr_q  <= '0;
      count_q <= '0;
    end else begin
      rptr_q  <= rptr_q + Dw'(pop_o);
      if (push_i) wptr_q <= wptr_q + Dw'(n_push);
      count_q <= count_q - 16'(pop_o) + (push_i ? n_push : 16'd0);
    end
  end

  assign count_o = count_q;
  assign head_o     = ring_q[32'(rptr_q) * 16 +: 16];
  assign head_neg_o = neg_q[rptr_q];

`ifndef SYNTHESIS
  // The core pushes only what fits (the fifo_full stall of the cycle model).
  always @(posedge clk_i) begin
    if (push_i && !fits_o) $error("snpu_spike_fifo: push that does not fit");
  end
`endif

endmodule
