// The spike event scanner of one core: from a cursor (segment, position) it returns the next
// non-zero spike of the layer's source segments (up to 4, in order), in zero cycles: a mask
// of the segment's range, then a find-first-set word by word (snpu_pkg::ffs64). Each
// non-zero spike becomes one event and zero spikes cost nothing: the n_spk of the cycle model.
module snpu_spike_scan #(
  parameter int Sw = 64  // width of a source vector
) (
  input  logic              en_i,     // the sequencer needs the next spike this cycle
  input  logic [2:0]        n_src_i,
  input  logic [3:0][15:0]  begin_i,
  input  logic [3:0][15:0]  n_i,
  input  logic [Sw-1:0]     vec0_i,   // source vectors of segments 0..3 (fire bits)
  input  logic [Sw-1:0]     vec1_i,
  input  logic [Sw-1:0]     vec2_i,
  input  logic [Sw-1:0]     vec3_i,
  input  logic [Sw-1:0]     neg0_i,   // and their signs (inputs, signed IF layers)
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

  // The vectors padded to whole words (the same signals when Sw is a multiple of 64).
  logic [SW-1:0] pv0, pv1, pv2, pv3;
  assign pv0 = SW'(vec0_i);
  assign pv1 = SW'(vec1_i);
  assign pv2 = SW'(vec2_i);
  assign pv3 = SW'(vec3_i);

  // Word w of segment s's vector, and the sign of spike i of segment s: read from the ports
  // (no copy of the four vectors in the cycles that search).
  function automatic logic [63:0] vword(input logic [1:0] s, input int w);
    unique case (s)
      2'd0: return pv0[w*64 +: 64];
      2'd1: return pv1[w*64 +: 64];
      2'd2: return pv2[w*64 +: 64];
      default: return pv3[w*64 +: 64];
    endcase
  endfunction
  function automatic logic sign_of(input logic [1:0] s, input logic [Swb-1:0] i);
    unique case (s)
      2'd0: return neg0_i[i];
      2'd1: return neg1_i[i];
      2'd2: return neg2_i[i];
      default: return neg3_i[i];
    endcase
  endfunction

  logic [31:0]   lo, hi, lw, hw;
  logic [63:0]   word;

  // Only in the cycles whose result is used (en_i): segment by segment, word by word, the
  // range mask of one 64-bit word at a time, and no work after the first hit.
  always_comb begin
    found_o     = 1'b0;
    found_seg_o = '0;
    found_idx_o = '0;
    found_neg_o = 1'b0;
    {lo, hi, lw, hw} = '0;
    word = '0;
    if (en_i) begin
      for (int s = 0; s < 4; s++) begin
        if (!found_o && 3'(s) < n_src_i && 2'(s) >= cur_seg_i) begin
          lo = (2'(s) == cur_seg_i) ? 32'(cur_pos_i) : 32'(begin_i[s]);
          hi = 32'(begin_i[s]) + 32'(n_i[s]);
          for (int w = 0; w < SW / 64; w++) begin
            if (!found_o && hi > 32'(w * 64) && lo < 32'(w * 64 + 64)) begin
              // The segment's spikes in [lo, hi) within this word, then the lowest one.
              lw   = lo > 32'(w * 64) ? lo - 32'(w * 64) : 32'd0;
              hw   = hi - 32'(w * 64);
              word = vword(2'(s), w) & (64'hFFFF_FFFF_FFFF_FFFF << lw);
              if (hw < 32'd64) word = word & ((64'd1 << hw) - 64'd1);
              if (word != 64'd0) begin
                found_o     = 1'b1;
                found_seg_o = 2'(s);
                found_idx_o = 16'(32'(w) * 64 + 32'(ffs64(word)));
                found_neg_o = sign_of(2'(s), Swb'(found_idx_o));
              end
            end
          end
        end
      end
    end
  end

endmodule
