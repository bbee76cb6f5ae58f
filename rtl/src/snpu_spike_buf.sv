// Spike storage and the event scanner. Per sample it keeps the signed input spikes of the
// last ENC and the spike vector of every IF layer (docs/isa.md: sin[i], s[l][o]). Instead of a
// spike FIFO per layer the consumer walks the stored vector with a find-first-set over the
// layer's (up to 4) source segments, so each non-zero spike becomes one event and zero
// spikes cost nothing (event-driven, the cycle model's n_spk). The scan is combinational:
// from a cursor (segment, position) it returns the next spike at or after it.
module snpu_spike_buf #(
  parameter int MaxP   = 64,
  parameter int MaxL   = 8,
  parameter int MaxIn  = 64,
  parameter int MaxN   = 64,
  parameter int ELanes = 4,
  localparam int Sw  = (MaxIn > MaxN) ? MaxIn : MaxN,
  localparam int Pw  = $clog2(MaxP),
  localparam int Lw  = $clog2(MaxL),
  localparam int Iw  = $clog2(MaxIn),
  localparam int Swb = $clog2(Sw)
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic                    clr_i,
  // ENC write: inputs i0 .. i0+ELanes-1 of sample p.
  input  logic                    enc_we_i,
  input  logic [Pw-1:0]           enc_p_i,
  input  logic [15:0]             enc_i0_i,
  input  logic [ELanes-1:0]       enc_valid_i,
  input  logic [ELanes-1:0]       enc_fire_i,
  input  logic [ELanes-1:0]       enc_neg_i,
  // Layer commit: the whole spike vector of IF layer l, sample p.
  input  logic                    lay_we_i,
  input  logic [Pw-1:0]           lay_p_i,
  input  logic [Lw-1:0]           lay_l_i,
  input  logic [MaxN-1:0]         lay_spk_i,
  // Scanner.
  input  logic [Pw-1:0]           scan_p_i,
  input  logic [2:0]              n_src_i,
  input  logic [3:0]              src_kind_i,     // per segment: 0 input, 1 IF layer
  input  logic [3:0][Lw-1:0]      src_layer_i,
  input  logic [3:0][15:0]        src_begin_i,
  input  logic [3:0][15:0]        src_n_i,
  input  logic [1:0]              cur_seg_i,
  input  logic [15:0]             cur_pos_i,
  output logic                    found_o,
  output logic [1:0]              found_seg_o,
  output logic [15:0]             found_idx_o,
  output logic                    found_neg_o
);

  // Word arrays plus a valid bit per word: CLR is a one-cycle flash clear of the valid bits,
  // and an invalid word reads as 0.
  logic [MaxIn-1:0]     in_fire_q [MaxP];
  logic [MaxIn-1:0]     in_neg_q  [MaxP];
  logic [MaxN-1:0]      spk_q     [MaxP*MaxL];
  logic [MaxP-1:0]      in_valid_q;
  logic [MaxP*MaxL-1:0] spk_valid_q;

  function automatic logic [MaxIn-1:0] in_rd(input logic [MaxIn-1:0] w, input logic v);
    return v ? w : '0;
  endfunction

  // The group of ELanes encoder results merged into the sample's input word.
  logic [MaxIn-1:0] fire_w, neg_w;
  always_comb begin
    fire_w = in_rd(in_fire_q[enc_p_i], in_valid_q[enc_p_i]);
    neg_w  = in_rd(in_neg_q[enc_p_i], in_valid_q[enc_p_i]);
    for (int e = 0; e < ELanes; e++) begin
      if (enc_valid_i[e] && (32'(enc_i0_i) + 32'(e)) < MaxIn) begin
        fire_w[Iw'(32'(enc_i0_i) + 32'(e))] = enc_fire_i[e];
        neg_w[Iw'(32'(enc_i0_i) + 32'(e))]  = enc_neg_i[e];
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (enc_we_i) begin
      in_fire_q[enc_p_i] <= fire_w;
      in_neg_q[enc_p_i]  <= neg_w;
    end
    if (lay_we_i) begin
      spk_q[32'(lay_p_i) * MaxL + 32'(lay_l_i)] <= lay_spk_i;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_valid_q  <= '0;
      spk_valid_q <= '0;
    end else if (clr_i) begin
      in_valid_q  <= '0;
      spk_valid_q <= '0;
    end else begin
      if (enc_we_i) in_valid_q[enc_p_i] <= 1'b1;
      if (lay_we_i) spk_valid_q[32'(lay_p_i) * MaxL + 32'(lay_l_i)] <= 1'b1;
    end
  end

  // Find the first spike at or after the cursor, segments in order.
  logic [Sw-1:0] vec [4];
  logic [Sw-1:0] neg [4];
  logic          hit [4];
  logic [15:0]   idx [4];

  always_comb begin
    found_o     = 1'b0;
    found_seg_o = '0;
    found_idx_o = '0;
    found_neg_o = 1'b0;
    for (int s = 0; s < 4; s++) begin
      vec[s] = '0;
      neg[s] = '0;
      if (src_kind_i[s]) begin
        if (spk_valid_q[32'(scan_p_i) * MaxL + 32'(src_layer_i[s])]) begin
          vec[s] = Sw'(spk_q[32'(scan_p_i) * MaxL + 32'(src_layer_i[s])]);
        end
      end else begin
        vec[s] = Sw'(in_rd(in_fire_q[scan_p_i], in_valid_q[scan_p_i]));
        neg[s] = Sw'(in_rd(in_neg_q[scan_p_i], in_valid_q[scan_p_i]));
      end
      hit[s] = 1'b0;
      idx[s] = '0;
      if (3'(s) < n_src_i && 2'(s) >= cur_seg_i) begin
        for (int b = Sw - 1; b >= 0; b--) begin
          if (vec[s][b] && 32'(b) < 32'(src_begin_i[s]) + 32'(src_n_i[s]) &&
              32'(b) >= ((2'(s) == cur_seg_i) ? 32'(cur_pos_i) : 32'(src_begin_i[s]))) begin
            hit[s] = 1'b1;
            idx[s] = 16'(b);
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
