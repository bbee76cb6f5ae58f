// One IF / OUT neuron update (docs/isa.md, LAYER; Eq. 7/8 and Eq. 14 of the paper).
//   IF : z = sat_vmem(v + b + psum); fire iff z >= 2^F; v' = fire ? z - 2^F : z
//   OUT: acc' = sat_acc(acc + b + psum)
// The one saturation per neuron per step happens here and nowhere else; sat_o flags it.
// en_i = 0 (a cycle without write-back) skips the update: all outputs 0.
module snpu_neuron (
  input  logic               en_i,
  input  logic               is_out_i,     // 1: OUT (integrate only), 0: IF
  input  logic [5:0]         vmem_bits_i,  // 8..32
  input  logic [5:0]         thr_exp_i,    // F, V_th = 2^F
  input  logic signed [47:0] state_i,      // v (sign-extended) or acc
  input  logic signed [31:0] bias_i,
  input  logic signed [31:0] psum_i,
  output logic signed [47:0] state_o,
  output logic               fire_o,
  output logic               sat_o
);

  logic signed [49:0] sum;
  logic signed [49:0] hi;
  logic signed [49:0] lo;
  logic signed [49:0] z;
  logic signed [49:0] thr;

  always_comb begin
    sum     = '0;
    hi      = '0;
    lo      = '0;
    z       = '0;
    thr     = '0;
    sat_o   = 1'b0;
    fire_o  = 1'b0;
    state_o = '0;
    if (en_i) begin
      sum = 50'(state_i) + 50'(bias_i) + 50'(psum_i);
      if (is_out_i) begin
        hi = (50'sd1 <<< (snpu_pkg::AccBits - 1)) - 50'sd1;
      end else begin
        hi = (50'sd1 <<< (vmem_bits_i - 6'd1)) - 50'sd1;
      end
      lo = -hi - 50'sd1;
      z = sum;
      if (sum > hi) begin
        z = hi;
        sat_o = 1'b1;
      end else if (sum < lo) begin
        z = lo;
        sat_o = 1'b1;
      end
      thr = 50'sd1 <<< thr_exp_i;
      state_o = z[47:0];
      // 2^F above the Acc range can never be reached: no spike (and no shift overflow).
      if (!is_out_i && thr_exp_i < 6'd48 && z >= thr) begin
        fire_o = 1'b1;
        state_o = 48'(z - thr);
      end
    end
  end

endmodule
