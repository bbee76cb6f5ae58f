// The spike router: takes one spike per cycle per core from the cores' FIFOs and delivers it
// to every core (the spike buffer) after H = hop_cycles * hops cycles, a delay line per core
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

  localparam int Hw = $clog2(MaxH);

  for (genvar c = 0; c < NCores; c++) begin : g_port
    logic [MaxH-1:0] v_q;
    logic [15:0]     idx_q [MaxH];

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        v_q <= '0;
      end else begin
        v_q <= {v_q[MaxH-2:0], in_valid_i[c]};
      end
    end
    always_ff @(posedge clk_i) idx_q[0] <= in_idx_i[c];
    for (genvar h = 1; h < MaxH; h++) begin : g_stage
      always_ff @(posedge clk_i) idx_q[h] <= idx_q[h-1];
    end

    // A spike popped in cycle X is in stage h during cycle X+1+h: it is delivered from stage
    // H-1 during cycle X+H, the last cycle of the core's H hop cycles.
    always_comb begin
      out_valid_o[c] = 1'b0;
      out_idx_o[c]   = '0;
      if (hop_i == 8'd0) begin
        out_valid_o[c] = in_valid_i[c];
        out_idx_o[c]   = in_idx_i[c];
      end else if (32'(hop_i) <= MaxH) begin
        out_valid_o[c] = v_q[Hw'(hop_i - 8'd1)];
        out_idx_o[c]   = idx_q[Hw'(hop_i - 8'd1)];
      end
    end
  end

endmodule
