// The spike router: takes one spike per cycle per core from the cores' FIFOs and delivers it
// to every core (the spike buffer) after H = hop_cycles * hops cycles, a ring per core
// (docs/architecture.md, v1.1: router latency of the last spike). hop_i <= MaxH.
module snpu_router #(
  parameter int NCores = 2,
  parameter int MaxH   = 8
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic [7:0]              hop_i,
  input  logic [NCores-1:0]       in_valid_i,
  input  logic [NCores-1:0][15:0] in_idx_i,
  output logic [NCores-1:0]       out_valid_o,
  output logic [NCores-1:0][15:0] out_idx_o
);

  localparam int Hw = $clog2(MaxH);  // MaxH is a power of two

  // One ring of MaxH slots per port, written every cycle at wpos (valid bit and index) and
  // read H slots behind it: a spike popped in cycle X is delivered during cycle X+H, the last
  // cycle of the core's H hop cycles.
  logic [Hw-1:0] wpos_q, rpos;
  assign rpos = wpos_q - Hw'(hop_i);

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      wpos_q <= '0;
    end else begin
      wpos_q <= wpos_q + 1'b1;
    end
  end

  for (genvar c = 0; c < NCores; c++) begin : g_port
    logic [MaxH-1:0] v_q;
    logic [15:0]     idx_q [MaxH];

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        v_q <= '0;
      end else begin
        v_q[wpos_q] <= in_valid_i[c];
      end
    end
    always_ff @(posedge clk_i) idx_q[wpos_q] <= in_idx_i[c];

    always_comb begin
      out_valid_o[c] = 1'b0;
      out_idx_o[c]   = '0;
      if (hop_i == 8'd0) begin
        out_valid_o[c] = in_valid_i[c];
        out_idx_o[c]   = in_idx_i[c];
      end else if (32'(hop_i) <= MaxH) begin
        out_valid_o[c] = v_q[rpos];
        out_idx_o[c]   = idx_q[rpos];
      end
    end
  end

endmodule
