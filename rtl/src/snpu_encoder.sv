// The input spike encoder, ELanes inputs per cycle (docs/numerics.md, Encoder):
//   Poisson      : fire iff (hash(seed, s, i, t) >> 1) < |q|, spike = sign(q)
//   deterministic: enc += |q|; fire iff enc >= 2^31, then enc -= 2^31
// Combinational: the controller sequences groups of ELanes inputs and writes the results.
module snpu_encoder #(
  parameter int ELanes = 4
) (
  input  logic                     coding_i,   // 0 Poisson, 1 deterministic
  input  logic [31:0]              seed_i,
  input  logic [31:0]              sample_id_i,
  input  logic [15:0]              t_i,
  input  logic [15:0]              i0_i,       // index of lane 0's input
  input  logic [ELanes-1:0][31:0]  rate_i,     // Rate, signed
  input  logic [ELanes-1:0][31:0]  enc_i,      // deterministic accumulators
  output logic [ELanes-1:0]        fire_o,
  output logic [ELanes-1:0]        neg_o,
  output logic [ELanes-1:0][31:0]  enc_o
);

  for (genvar e = 0; e < ELanes; e++) begin : g_lane
    logic [31:0] mag;
    logic [31:0] h;
    logic [31:0] acc;
    always_comb begin
      mag = rate_i[e][31] ? (~rate_i[e] + 32'd1) : rate_i[e];
      h = snpu_pkg::hash32(seed_i, sample_id_i, 32'(i0_i) + 32'(e), 32'(t_i));
      acc = enc_i[e] + mag;
      enc_o[e] = enc_i[e];
      fire_o[e] = 1'b0;
      if (coding_i) begin
        enc_o[e] = acc;
        if (acc >= 32'h8000_0000) begin
          fire_o[e] = 1'b1;
          enc_o[e] = acc - 32'h8000_0000;
        end
      end else begin
        fire_o[e] = (h >> 1) < mag;
      end
      neg_o[e] = rate_i[e][31];
    end
  end

endmodule
