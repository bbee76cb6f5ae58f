// One IF / OUT neuron update (docs/isa.md, LAYER; Eq. 7/8 and Eq. 14 of the paper).
//   IF : z = sat_vmem(v + b + psum); fire iff z >= 2^F; v' = fire ? z - 2^F : z
//   signed IF (sgn_i, docs/isa.md "Signed IF layers"): the same, and else if z < 0 while the
//        net count c > 0 a -1 spike (neg_o), v' = z + 2^F, c' = c - 1 (c' = c + 1 for a +1);
//        the state word is {3'b0, c[12:0], v[31:0]} (v as 32-bit two's complement)
//   OUT: acc' = sat_acc(acc + b + psum)
// The one saturation per neuron per step happens here and nowhere else; sat_o flags it. The
// second compare and the count update are in the same combinational step (no extra cycle).
// en_i = 0 (a cycle without write-back) skips the update: all outputs 0.
module snpu_neuron (
  input  logic               en_i,
  input  logic               is_out_i,     // 1: OUT (integrate only), 0: IF
  input  logic               sgn_i,        // signed IF layer (IF only)
  input  logic [5:0]         vmem_bits_i,  // 8..32
  input  logic [5:0]         thr_exp_i,    // F, V_th = 2^F
  input  logic signed [47:0] state_i,      // v (sign-extended), acc, or {c, v} of a signed IF
  input  logic signed [31:0] bias_i,
  input  logic signed [31:0] psum_i,
  output logic signed [47:0] state_o,
  output logic               fire_o,       // a spike, of either sign
  output logic               neg_o,        // the spike is -1 (signed IF only)
  output logic               sat_o
);

  localparam int CntLo = 32;  // the count's bits [44:32] of a signed IF neuron's word

  logic signed [49:0] v;
  logic signed [49:0] sum;
  logic signed [49:0] hi;
  logic signed [49:0] lo;
  logic signed [49:0] z;
  logic signed [49:0] thr;
  logic        [12:0] c, c_new;
  logic        [47:0] nv;                  // the new v (or acc)
  logic               sg;                  // a signed IF update
  logic        [2:0]  unused_top;          // bits 47:45 of a signed word (always 0)

  assign unused_top = state_i[47:45];

  always_comb begin
    v       = '0;
    sum     = '0;
    hi      = '0;
    lo      = '0;
    z       = '0;
    thr     = '0;
    c       = '0;
    c_new   = '0;
    nv      = '0;
    sg      = 1'b0;
    sat_o   = 1'b0;
    fire_o  = 1'b0;
    neg_o   = 1'b0;
    state_o = '0;
    if (en_i) begin
      sg = sgn_i && !is_out_i;
      if (sg) begin
        v = 50'($signed(state_i[31:0]));
        c = state_i[CntLo +: 13];
      end else begin
        v = 50'(state_i);
      end
      c_new = c;
      sum = v + 50'(bias_i) + 50'(psum_i);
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
      nv = z[47:0];
      // 2^F above the Acc range can never be reached: no spike (and no shift overflow).
      if (!is_out_i && thr_exp_i < 6'd48 && z >= thr) begin
        fire_o = 1'b1;
        nv     = 48'(z - thr);
        c_new  = c + 13'd1;  // c <= t <= 8191: no wrap
      end else if (sg && thr_exp_i < 6'd48 && z < 50'sd0 && c != 13'd0) begin
        // Take one earlier spike back: z + 2^F < 2^F needs no clamp (docs/isa.md).
        fire_o = 1'b1;
        neg_o  = 1'b1;
        nv     = 48'(z + thr);
        c_new  = c - 13'd1;
      end
      state_o = sg ? {3'b000, c_new, nv[31:0]} : nv;
    end
  end

endmodule
