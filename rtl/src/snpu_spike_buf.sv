// Spike storage. Per window slot k (docs/isa.md "Windows": slot k is step t + k of the window;
// one slot, k = 0, without windows) and sample it keeps the signed input spikes of the ENC and
// the spike vector of every IF layer (docs/isa.md: sin[i], s[l][o]), each with its sign vector
// (1: -1; an input's sign, or a signed IF layer's -1 spike; always 0 for an unsigned layer). The
// router delivers a layer's spikes one by one, with their signs, straight into the vectors; every core has its own bank (the bits of
// the neurons it owns), so the deliveries of one cycle never meet in one word, and a vector is
// the OR of the banks. Each stored word carries the tag of the window that wrote it (the
// controller's tag changes with CLR, SETT and LOOP): a word of an older window reads as 0, so the
// first delivery of a window replaces the word and the later ones set their bits, and a vector
// with no spike in this window is empty without being cleared. A layer reads only its sources,
// the input and earlier layers, never the vectors being delivered.
//   event order: the vectors of the current (slot, sample) for the cores' scanners; deliveries
//     go to (slot, sample) of the step;
//   time_batched: the union (OR) of the window's slots of the batch's samples for the
//     scanners, registered in the batch step's first cycle; per core the (slot, sample) bits of
//     the row its scanner found (the row's adds), and deliveries carry {slot, batch index}.
module snpu_spike_buf #(
  parameter int MaxP   = 64,
  parameter int MaxL   = 8,
  parameter int MaxIn  = 64,
  parameter int MaxN   = 64,
  parameter int ELanes = 4,
  parameter int NCores = 2,
  parameter int WMax   = 8,      // window slots
  parameter int SMax   = 8,      // samples of a time_batched batch
  parameter int BMax   = 32,     // (slot, sample) pairs of a batch's window: W · S <= BMax
  parameter bit Windows = 1'b1,  // 0: the event model (one slot, no union, no queries)
  localparam int Sw  = (MaxIn > MaxN) ? MaxIn : MaxN,
  localparam int Pw  = $clog2(MaxP),
  localparam int Lw  = $clog2(MaxL),
  localparam int Iw  = $clog2(MaxIn),
  localparam int Nw  = $clog2(MaxN),
  localparam int Kw  = WMax > 1 ? $clog2(WMax) : 1,
  localparam int Bw  = BMax > 1 ? $clog2(BMax) : 1,
  localparam int BIw = SMax > 1 ? $clog2(SMax) : 1   // the batch index of a spike id
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic [31:0]             tag_i,          // the window's tag
  input  logic [Pw-1:0]           p_i,            // current sample
  input  logic [Kw-1:0]           k_i,            // current window slot
  // ENC write: inputs i0 .. i0+ELanes-1 of sample p at slot k.
  input  logic                    enc_we_i,
  input  logic [15:0]             enc_i0_i,
  input  logic [ELanes-1:0]       enc_valid_i,
  input  logic [ELanes-1:0]       enc_fire_i,
  input  logic [ELanes-1:0]       enc_neg_i,
  // Router deliveries of the current layer step (id = {slot, batch index, neuron} in a
  // time_batched step, the neuron otherwise).
  input  logic                    step_i,         // a layer step starts (its sources change)
  input  logic [Lw-1:0]           lay_i,
  input  logic [NCores-1:0]       dlv_valid_i,
  input  logic [NCores-1:0][15:0] dlv_idx_i,
  input  logic [NCores-1:0]       dlv_neg_i,      // the delivered spike is -1
  // time_batched: the window's steps and the batch's samples.
  input  logic                    tb_i,
  input  logic [15:0]             win_i,
  input  logic [15:0]             bs_i,
  input  logic [SMax-1:0][Pw-1:0] bl_i,
  input  logic                    union_i,        // register the union this cycle
  input  logic [NCores-1:0]       q_en_i,         // per core: the (slot, sample) bits of
  input  logic [NCores-1:0][1:0]  q_seg_i,        // spike q_idx of segment q_seg
  input  logic [NCores-1:0][15:0] q_idx_i,
  output logic [NCores-1:0][BMax-1:0] q_mask_o,   // bit k * S + s
  output logic [NCores-1:0][BMax-1:0] q_neg_o,
  // Source vectors for the current layer's segments.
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

  // A time_batched spike id {slot, batch index, neuron} must fit the router's 16 bits: an
  // elaboration error (Icarus 11 has no elaboration-time $error; Verilator builds the models).
`ifndef __ICARUS__
  if (Kw + BIw + Nw > 16) begin : g_id_check
    $error("snpu_spike_buf: spike id {slot %0d, batch index %0d, neuron %0d bits} exceeds 16 bits",
           Kw, BIw, Nw);
  end
`endif

  localparam int NIn  = WMax * MaxP;         // input words: slot * MaxP + p
  localparam int NSpk = WMax * MaxP * MaxL;  // layer words: (slot * MaxP + p) * MaxL + l
  localparam int IAw  = $clog2(NIn);
  localparam int SAw  = $clog2(NSpk);

  // The loop order and the slot as the datapath sees them (constants in the event model).
  logic          tb;
  logic [Kw-1:0] k_cur;
  assign tb    = Windows && tb_i;
  assign k_cur = Windows ? k_i : '0;

  function automatic logic [IAw-1:0] in_addr(input logic [Kw-1:0] k, input logic [Pw-1:0] p);
    return IAw'(32'(k) * MaxP + 32'(p));
  endfunction
  function automatic logic [SAw-1:0] spk_addr(input logic [Kw-1:0] k, input logic [Pw-1:0] p,
                                              input logic [Lw-1:0] l);
    return SAw'((32'(k) * MaxP + 32'(p)) * MaxL + 32'(l));
  endfunction

  // ---------------------------------------------------------------- inputs (one bank)
  logic [MaxIn-1:0] in_fire_q [NIn];
  logic [MaxIn-1:0] in_neg_q  [NIn];
  logic [31:0]      in_tag_q  [NIn];

  // The group of ELanes encoder results merged into the sample's input word (formed only in
  // the cycles that write it).
  logic [MaxIn-1:0] fire_w, neg_w;
  always_comb begin
    fire_w = '0;
    neg_w  = '0;
    if (enc_we_i && in_tag_q[in_addr(k_cur, p_i)] == tag_i) begin
      fire_w = in_fire_q[in_addr(k_cur, p_i)];
      neg_w  = in_neg_q[in_addr(k_cur, p_i)];
    end
    if (enc_we_i) begin
      for (int e = 0; e < ELanes; e++) begin
        if (enc_valid_i[e] && (32'(enc_i0_i) + 32'(e)) < MaxIn) begin
          fire_w[Iw'(32'(enc_i0_i) + 32'(e))] = enc_fire_i[e];
          neg_w[Iw'(32'(enc_i0_i) + 32'(e))]  = enc_neg_i[e];
        end
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (enc_we_i) begin
      in_fire_q[in_addr(k_cur, p_i)] <= fire_w;
      in_neg_q[in_addr(k_cur, p_i)]  <= neg_w;
      in_tag_q[in_addr(k_cur, p_i)]  <= tag_i;
    end
  end

  function automatic logic [MaxIn-1:0] in_word(input logic [Kw-1:0] k, input logic [Pw-1:0] p);
    return in_tag_q[in_addr(k, p)] == tag_i ? in_fire_q[in_addr(k, p)] : '0;
  endfunction
  function automatic logic [MaxIn-1:0] in_sign(input logic [Kw-1:0] k, input logic [Pw-1:0] p);
    return in_tag_q[in_addr(k, p)] == tag_i ? in_neg_q[in_addr(k, p)] : '0;
  endfunction

  // The (slot, sample) pairs of a time_batched batch's window, in psum-entry order u = k * S + s
  // (formed only while the union or a query needs them).
  // The loops over them have run-time bounds (nu entries): Verilator keeps them as loops instead
  // of unrolling them into the event order's per-cycle code.
  logic [BMax-1:0]           wv;
  logic [BMax-1:0][Kw-1:0]   wk;
  logic [BMax-1:0][Pw-1:0]   wp;
  int                        nu;
  assign nu = 32'(win_i) * 32'(bs_i) < BMax ? 32'(win_i) * 32'(bs_i) : BMax;
  always_comb begin
    wv = '0;
    wk = '0;
    wp = '0;
    if (Windows && (union_i || q_en_i != '0)) begin
      for (int k = 0; k < 32'(win_i) && k < WMax; k++) begin
        for (int j = 0; j < 32'(bs_i) && j < SMax; j++) begin
          if (32'(k) * 32'(bs_i) + 32'(j) < BMax) begin
            wv[Bw'(32'(k) * 32'(bs_i) + 32'(j))] = 1'b1;
            wk[Bw'(32'(k) * 32'(bs_i) + 32'(j))] = Kw'(k);
            wp[Bw'(32'(k) * 32'(bs_i) + 32'(j))] = bl_i[j];
          end
        end
      end
    end
  end

  // ---------------------------------------------------------------- layer vectors (a bank per core)
  // [word][bank]: the banks of one vector side by side (one read touches one place); sgn_q is
  // the vector's sign bits (2-bit spikes {fire, sign}, docs/architecture.md "Signed IF layers").
  logic [MaxN-1:0] spk_q [NSpk][NCores];
  logic [MaxN-1:0] sgn_q [NSpk][NCores];
  logic [31:0]     tag_q [NSpk][NCores];

  // Bank c takes core c's delivery: {slot, batch index} of a time_batched step, the step's
  // (slot, sample) otherwise.
  for (genvar c = 0; c < NCores; c++) begin : g_bank
    logic [Kw-1:0]  dk;
    logic [Pw-1:0]  dp;
    logic [Nw-1:0]  dn;
    logic [SAw-1:0] da;
    always_comb begin
      dk = k_cur;
      dp = p_i;
      dn = dlv_idx_i[c][Nw-1:0];
      if (tb) begin
        dk = dlv_idx_i[c][Nw+BIw +: Kw];
        dp = bl_i[dlv_idx_i[c][Nw +: BIw]];
      end
      da = spk_addr(dk, dp, lay_i);
    end

    always_ff @(posedge clk_i) begin
      if (dlv_valid_i[c]) begin
        if (tag_q[da][c] == tag_i) begin
          spk_q[da][c][dn] <= 1'b1;
          sgn_q[da][c][dn] <= dlv_neg_i[c];
        end else begin  // the window's first spike of the vector: an older word is replaced
          spk_q[da][c] <= MaxN'(1) << dn;
          sgn_q[da][c] <= MaxN'(dlv_neg_i[c]) << dn;
          tag_q[da][c] <= tag_i;
        end
      end
    end
  end

  // A layer vector of this window: the OR of the banks' words (older words read as 0); sgn: its
  // sign bits instead (a bank's sign bits are set only where its fire bits are).
  function automatic logic [MaxN-1:0] spk_word(input logic [SAw-1:0] a, input logic sgn);
    logic [MaxN-1:0] w;
    w = '0;
    for (int c = 0; c < NCores; c++) begin
      if (tag_q[a][c] == tag_i) w = w | (sgn ? sgn_q[a][c] : spk_q[a][c]);
    end
    return w;
  endfunction

  // ---------------------------------------------------------------- reads
  logic [3:0][Sw-1:0] union_q, union_in;
  logic [Sw-1:0]      vec [4];
  logic [Sw-1:0]      neg [4];

  // The union of the inputs and of the banks' layer vectors over the batch's window.
  always_comb begin
    union_in = '0;
    if (Windows && union_i) begin
      for (int s = 0; s < 4; s++) begin
        if (src_kind_i[s]) begin
          for (int u = 0; u < nu; u++) begin
            if (wv[u]) union_in[s] = union_in[s] | Sw'(spk_word(spk_addr(wk[u], wp[u], src_layer_i[s]), 1'b0));
          end
        end else begin
          for (int u = 0; u < nu; u++) begin
            if (wv[u]) union_in[s] = union_in[s] | Sw'(in_word(wk[u], wp[u]));
          end
        end
      end
    end
  end

  // Read only in the cycles in which a core's scanner uses them (rd_en_i); 0 otherwise. An
  // event-order step reads its (slot, sample) sources from the banks once, in its first scan,
  // into the source register, which serves its later scans (the sources do not change during
  // a layer: they are the input and earlier layers).
  logic [3:0][Sw-1:0] src_vec_q, src_neg_q, rd_vec, rd_neg;
  logic               src_ok_q;
  always_comb begin
    rd_vec = '0;
    rd_neg = '0;
    if (rd_en_i && !tb && !src_ok_q) begin
      for (int s = 0; s < 4; s++) begin
        if (src_kind_i[s]) begin
          rd_vec[s] = Sw'(spk_word(spk_addr(k_cur, p_i, src_layer_i[s]), 1'b0));
          rd_neg[s] = Sw'(spk_word(spk_addr(k_cur, p_i, src_layer_i[s]), 1'b1));
        end else begin
          rd_vec[s] = Sw'(in_word(k_cur, p_i));
          rd_neg[s] = Sw'(in_sign(k_cur, p_i));
        end
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      union_q  <= '0;
      src_ok_q <= 1'b0;
    end else begin
      if (Windows && union_i) union_q <= union_in;  // a batch step's first cycle
      src_ok_q <= !step_i && (src_ok_q || (rd_en_i && !tb));
    end
  end
  always_ff @(posedge clk_i) begin
    if (rd_en_i && !tb && !src_ok_q) begin
      src_vec_q <= rd_vec;
      src_neg_q <= rd_neg;
    end
  end

  always_comb begin
    for (int s = 0; s < 4; s++) begin
      vec[s] = '0;
      neg[s] = '0;
      if (!rd_en_i) begin
        // no reader this cycle
      end else if (tb) begin
        vec[s] = union_q[s];
      end else if (src_ok_q) begin
        vec[s] = src_vec_q[s];
        neg[s] = src_neg_q[s];
      end else begin
        vec[s] = rd_vec[s];
        neg[s] = rd_neg[s];
      end
    end
  end

  // The (slot, sample) bits of each core's row, and their signs.
  always_comb begin
    logic [MaxIn-1:0] w_f, w_n;
    logic [MaxN-1:0]  w_l, w_s;
    w_f = '0;
    w_n = '0;
    w_l = '0;
    w_s = '0;
    q_mask_o = '0;
    q_neg_o  = '0;
    for (int r = 0; r < NCores; r++) begin
      if (Windows && q_en_i[r]) begin
        if (src_kind_i[q_seg_i[r]]) begin
          for (int u = 0; u < nu; u++) begin
            w_l = spk_word(spk_addr(wk[u], wp[u], src_layer_i[q_seg_i[r]]), 1'b0);
            w_s = spk_word(spk_addr(wk[u], wp[u], src_layer_i[q_seg_i[r]]), 1'b1);
            q_mask_o[r][u] = wv[u] && w_l[Nw'(q_idx_i[r])];
            q_neg_o[r][u]  = wv[u] && w_s[Nw'(q_idx_i[r])];
          end
        end else begin
          for (int u = 0; u < nu; u++) begin
            w_f = in_word(wk[u], wp[u]);
            w_n = in_sign(wk[u], wp[u]);
            q_mask_o[r][u] = wv[u] && w_f[Iw'(q_idx_i[r])];
            q_neg_o[r][u]  = wv[u] && w_n[Iw'(q_idx_i[r])];
          end
        end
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
