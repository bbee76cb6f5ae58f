// One accumulate-only (AC) lane: psum += spike * W, spike in {-1, +1}. No multiplier: the
// sign selects add or subtract (the paper's point: an SNN needs ACs, not MACs). psum is int32
// and cannot overflow (docs/numerics.md: fan-in <= 65535, |W| <= 2^15).
module snpu_ac_lane (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               clear_i,   // start of a chunk
  input  logic               add_i,     // one spike's weight arrives
  input  logic               neg_i,     // spike is -1
  input  logic signed [15:0] weight_i,
  output logic signed [31:0] psum_o
);

  logic signed [31:0] psum_q;

  // The register changes only on a clear or an add (most cycles it holds).
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      psum_q <= '0;
    end else if (clear_i) begin
      psum_q <= '0;
    end else if (add_i) begin
      psum_q <= neg_i ? psum_q - 32'(weight_i) : psum_q + 32'(weight_i);
    end
  end

  assign psum_o = psum_q;

endmodule
