// Spike storage. Per sample it keeps the signed input spikes of the last ENC and the spike
// vector of every IF layer (docs/isa.md: sin[i], s[l][o]). During a layer step the router
// delivers the layer's spikes one by one into a staging vector; the step's last cycle commits
// it as s[l] of the sample, so a layer reads its sources' spikes of the same step and never a
// half-written vector. Reads: the four source-segment vectors of the current sample, in the
// cycles in which a core's scanner uses them.
module snpu_spike_buf #(
  parameter int MaxP   = 64,
  parameter int MaxL   = 8,
  parameter int MaxIn  = 64,
  parameter int MaxN   = 64,
  parameter int ELanes = 4,
  parameter int NCores = 2,
  localparam int Sw  = (MaxIn > MaxN) ? MaxIn : MaxN,
  localparam int Pw  = $clog2(MaxP),
  localparam int Lw  = $clog2(MaxL),
  localparam int Iw  = $clog2(MaxIn),
  localparam int Nw  = $clog2(MaxN)
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic                    clr_i,
  input  logic [Pw-1:0]           p_i,            // current sample
  // ENC write: inputs i0 .. i0+ELanes-1 of sample p.
  input  logic                    enc_we_i,
  input  logic [15:0]             enc_i0_i,
  input  logic [ELanes-1:0]       enc_valid_i,
  input  logic [ELanes-1:0]       enc_fire_i,
  input  logic [ELanes-1:0]       enc_neg_i,
  // Router deliveries of the current layer step, and the commit in its last cycle.
  input  logic                    stage_clr_i,
  input  logic [NCores-1:0]       dlv_valid_i,
  input  logic [NCores-1:0][15:0] dlv_idx_i,
  input  logic                    commit_i,
  input  logic [Lw-1:0]           commit_l_i,
  // Source vectors of sample p for the current layer's segments.
  input  logic                    rd_en_i,        // a core's scanner reads them this cycle
  input  logic [3:0]              src_kind_i,     // per segment: 0 input, 1 IF layer
  input  logic [3:0][Lw-1:0]      src_layer_i,
  output logic [Sw-1:0]           vec0_o,
  output logic [Sw-1:0]           vec1_o,
  output logic [Sw-1:0]           vec2_o,
  output logic [Sw-1:0]           vec3_o,
  output logic [Sw-1:0]           neg0_o,
  output logic [Sw-1:0]           neg1_o,
  output logic [Sw-1:0]           neg2_o,
  output logic [Sw-1:0]           neg3_o
);

  // Word arrays plus a valid bit per word: CLR is a one-cycle flash clear of the valid bits,
  // and an invalid word reads as 0.
  logic [MaxIn-1:0]     in_fire_q [MaxP];
  logic [MaxIn-1:0]     in_neg_q  [MaxP];
  logic [MaxN-1:0]      spk_q     [MaxP*MaxL];
  logic [MaxP-1:0]      in_valid_q;
  logic [MaxP*MaxL-1:0] spk_valid_q;
  logic [MaxN-1:0]      stage_d, stage_q, stage_or;

  function automatic logic [MaxIn-1:0] in_rd(input logic [MaxIn-1:0] w, input logic v);
    return v ? w : '0;
  endfunction

  // The group of ELanes encoder results merged into the sample's input word.
  logic [MaxIn-1:0] fire_w, neg_w;
  // Formed only in the cycles that write it.
  always_comb begin
    fire_w = '0;
    neg_w  = '0;
    if (enc_we_i) begin
      fire_w = in_rd(in_fire_q[p_i], in_valid_q[p_i]);
      neg_w  = in_rd(in_neg_q[p_i], in_valid_q[p_i]);
      for (int e = 0; e < ELanes; e++) begin
        if (enc_valid_i[e] && (32'(enc_i0_i) + 32'(e)) < MaxIn) begin
          fire_w[Iw'(32'(enc_i0_i) + 32'(e))] = enc_fire_i[e];
          neg_w[Iw'(32'(enc_i0_i) + 32'(e))]  = enc_neg_i[e];
        end
      end
    end
  end

  // The commit takes this cycle's deliveries too; a new step starts from an empty stage.
  always_comb begin
    stage_or = stage_q;
    for (int c = 0; c < NCores; c++) begin
      if (dlv_valid_i[c] && 32'(dlv_idx_i[c]) < MaxN) stage_or[Nw'(dlv_idx_i[c])] = 1'b1;
    end
    stage_d = stage_clr_i ? '0 : stage_or;
  end

  always_ff @(posedge clk_i) begin
    if (enc_we_i) begin
      in_fire_q[p_i] <= fire_w;
      in_neg_q[p_i]  <= neg_w;
    end
    if (commit_i) begin
      spk_q[32'(p_i) * MaxL + 32'(commit_l_i)] <= stage_or;
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_valid_q  <= '0;
      spk_valid_q <= '0;
      stage_q     <= '0;
    end else begin
      stage_q <= stage_d;
      if (clr_i) begin
        in_valid_q  <= '0;
        spk_valid_q <= '0;
      end else begin
        if (enc_we_i) in_valid_q[p_i] <= 1'b1;
        if (commit_i) spk_valid_q[32'(p_i) * MaxL + 32'(commit_l_i)] <= 1'b1;
      end
    end
  end

  // Read only in the cycles in which a core's scanner uses them (rd_en_i); 0 otherwise.
  logic [Sw-1:0] vec [4];
  logic [Sw-1:0] neg [4];
  always_comb begin
    for (int s = 0; s < 4; s++) begin
      vec[s] = '0;
      neg[s] = '0;
      if (!rd_en_i) begin
        // no reader this cycle
      end else if (src_kind_i[s]) begin
        if (spk_valid_q[32'(p_i) * MaxL + 32'(src_layer_i[s])]) begin
          vec[s] = Sw'(spk_q[32'(p_i) * MaxL + 32'(src_layer_i[s])]);
        end
      end else begin
        vec[s] = Sw'(in_rd(in_fire_q[p_i], in_valid_q[p_i]));
        neg[s] = Sw'(in_rd(in_neg_q[p_i], in_valid_q[p_i]));
      end
    end
  end
  assign vec0_o = vec[0];
  assign vec1_o = vec[1];
  assign vec2_o = vec[2];
  assign vec3_o = vec[3];
  assign neg0_o = neg[0];
  assign neg1_o = neg[1];
  assign neg2_o = neg[2];
  assign neg3_o = neg[3];

endmodule
