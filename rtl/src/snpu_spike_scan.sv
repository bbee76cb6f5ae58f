// The spike event scanner of one core: from a cursor (segment, position) it returns the next
// non-zero spike of the layer's source segments (up to 4, in order), in zero cycles: a mask
// of the segment's range, then a find-first-set word by word (snpu_pkg::ffs64). Each
// non-zero spike becomes one event and zero spikes cost nothing: the n_spk of the cycle model.
module snpu_spike_scan #(
  parameter int Sw = 64  // width of a source vector
) (
  input  logic [2:0]        n_src_i,
  input  logic [3:0][15:0]  begin_i,
  input  logic [3:0][15:0]  n_i,
  input  logic [Sw-1:0]     vec0_i,   // source vectors of segments 0..3 (fire bits)
  input  logic [Sw-1:0]     vec1_i,
  input  logic [Sw-1:0]     vec2_i,
  input  logic [Sw-1:0]     vec3_i,
  input  logic [Sw-1:0]     neg0_i,   // and their signs (inputs only)
  input  logic [Sw-1:0]     neg1_i,
  input  logic [Sw-1:0]     neg2_i,
  input  logic [Sw-1:0]     neg3_i,
  input  logic [1:0]        cur_seg_i,
  input  logic [15:0]       cur_pos_i,
  output logic              found_o,
  output logic [1:0]        found_seg_o,
  output logic [15:0]       found_idx_o,
  output logic              found_neg_o
);

  localparam int Swb = (Sw > 1) ? $clog2(Sw) : 1;
  localparam int SW  = ((Sw + 63) / 64) * 64;  // the vectors in whole 64-bit words

  import snpu_pkg::ffs64;

  logic [Sw-1:0] vec [4];
  logic [Sw-1:0] neg [4];
  logic          hit [4];
  logic [15:0]   idx [4];
  logic [31:0]   lo, hi;
  logic [SW-1:0] m;

  always_comb begin
    vec[0] = vec0_i;
    vec[1] = vec1_i;
    vec[2] = vec2_i;
    vec[3] = vec3_i;
    neg[0] = neg0_i;
    neg[1] = neg1_i;
    neg[2] = neg2_i;
    neg[3] = neg3_i;
    found_o     = 1'b0;
    found_seg_o = '0;
    found_idx_o = '0;
    found_neg_o = 1'b0;
    lo = '0;
    hi = '0;
    m  = '0;
    for (int s = 0; s < 4; s++) begin
      hit[s] = 1'b0;
      idx[s] = '0;
      lo = (2'(s) == cur_seg_i) ? 32'(cur_pos_i) : 32'(begin_i[s]);
      hi = 32'(begin_i[s]) + 32'(n_i[s]);
      // The segment's spikes in [lo, hi), then the lowest one, word by word.
      m = SW'(vec[s]) & ({SW{1'b1}} << lo) & ~({SW{1'b1}} << hi);
      if (3'(s) < n_src_i && 2'(s) >= cur_seg_i) begin
        for (int w = SW / 64 - 1; w >= 0; w--) begin
          if (m[w*64 +: 64] != 64'd0) begin
            hit[s] = 1'b1;
            idx[s] = 16'(32'(w) * 64 + 32'(ffs64(m[w*64 +: 64])));
          end
        end
      end
    end
    for (int s = 3; s >= 0; s--) begin
      if (hit[s]) begin
        found_o     = 1'b1;
        found_seg_o = 2'(s);
        found_idx_o = idx[s];
        found_neg_o = neg[s][Swb'(idx[s])];
      end
    end
  end

endmodule
