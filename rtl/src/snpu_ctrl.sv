// The ISA controller/decoder (docs/isa.md) and the sequencer of the cycle model (v1) in
// docs/architecture.md. It holds the code memory, the layer descriptors, the configuration,
// the per-sample registers (active, t_act, sample_id, delta, input rates, encoder
// accumulators) and the performance counters. Per executed instruction: one issue cycle, then
//   ENC  : ceil(n_in / E) cycles per active sample          (state StEnc)
//   LAYER: per active sample, per chunk: 1 (StChunk) + n_spk * wf (StSpk) + vm (StWb)
//   ETS  : 1 cycle per sample of the packet                  (state StEts)
module snpu_ctrl #(
  parameter int NCores  = 2,
  parameter int NLanes  = 4,
  parameter int ELanes  = 4,
  parameter int MaxP    = 64,
  parameter int MaxL    = 8,
  parameter int MaxIn   = 64,
  parameter int MaxN    = 64,
  parameter int MaxCode = 256,
  parameter int WDepth  = 1024,
  parameter int BDepth  = 64,
  parameter int VDepth  = 1024,
  localparam int Pw  = $clog2(MaxP),
  localparam int Lw  = $clog2(MaxL),
  localparam int Cw  = $clog2(MaxCode),
  localparam int WAw = $clog2(WDepth),
  localparam int BAw = $clog2(BDepth),
  localparam int VAw = $clog2(VDepth)
) (
  input  logic                              clk_i,
  input  logic                              rst_ni,
  // Host.
  input  logic                              host_we_i,
  input  logic [3:0]                        host_sel_i,
  input  logic [31:0]                       host_addr_i,
  input  logic [63:0]                       host_data_i,
  input  logic [3:0]                        host_rsel_i,
  input  logic [31:0]                       host_raddr_i,
  output logic [63:0]                       host_rdata_o,
  input  logic                              start_i,
  output logic                              busy_o,
  output logic                              done_o,
  // Encoder.
  output logic                              enc_coding_o,
  output logic [31:0]                       enc_seed_o,
  output logic [31:0]                       enc_sid_o,
  output logic [15:0]                       enc_t_o,
  output logic [15:0]                       enc_i0_o,
  output logic [ELanes-1:0][31:0]           enc_rate_o,
  output logic [ELanes-1:0][31:0]           enc_acc_o,
  input  logic [ELanes-1:0]                 enc_fire_i,
  input  logic [ELanes-1:0][31:0]           enc_acc_i,
  // Spike buffer.
  output logic                              sb_clr_o,
  output logic                              sb_enc_we_o,
  output logic [Pw-1:0]                     sb_p_o,
  output logic [ELanes-1:0]                 sb_enc_valid_o,
  output logic                              sb_lay_we_o,
  output logic [Lw-1:0]                     sb_lay_l_o,
  output logic [MaxN-1:0]                   sb_lay_spk_o,
  output logic [2:0]                        sb_n_src_o,
  output logic [3:0]                        sb_src_kind_o,
  output logic [3:0][Lw-1:0]                sb_src_layer_o,
  output logic [3:0][15:0]                  sb_src_begin_o,
  output logic [3:0][15:0]                  sb_src_n_o,
  output logic [1:0]                        sb_cur_seg_o,
  output logic [15:0]                       sb_cur_pos_o,
  input  logic                              sb_found_i,
  input  logic [1:0]                        sb_found_seg_i,
  input  logic [15:0]                       sb_found_idx_i,
  input  logic                              sb_found_neg_i,
  // ETS unit.
  output logic                              ets_step_o,
  output logic                              ets_ray_start_o,
  output logic                              ets_active_o,
  output logic [15:0]                       ets_delta_o,
  output logic [63:0]                       ets_tau_o,
  output logic [5:0]                        ets_core_o,
  output logic [5:0]                        ets_lane_o,
  input  logic                              ets_stop_i,
  // Cores (broadcast control, per-core lane masks).
  output logic                              core_clr_o,
  output logic                              core_chunk_clear_o,
  output logic                              core_add_o,
  output logic                              core_neg_o,
  output logic [WAw-1:0]                    core_waddr_o,
  output logic [BAw-1:0]                    core_baddr_o,
  output logic [VAw-1:0]                    core_vaddr_o,
  output logic                              core_wb_o,
  output logic                              core_is_out_o,
  output logic [5:0]                        core_vmem_bits_o,
  output logic [5:0]                        core_thr_exp_o,
  output logic [NCores*NLanes-1:0]         core_valid_o,   // lane n of core c at c*NLanes+n
  input  logic [NCores*NLanes-1:0]         core_fire_i,
  input  logic [NCores*NLanes-1:0]         core_sat_i
);

  import snpu_pkg::*;

  typedef enum logic [2:0] {
    StIdle, StIssue, StEnc, StChunk, StSpk, StWb, StEts, StDone
  } state_e;

  // ---------------------------------------------------------------- host-written memories
  logic [31:0] code_q  [MaxCode];
  logic [31:0] desc_q  [MaxL * LdFields];
  logic [63:0] cfg_q   [CfgNum];
  logic [31:0] rate_q  [MaxP * MaxIn];
  logic [31:0] sid_q   [MaxP];
  logic [15:0] delta_q [MaxP];

  always_ff @(posedge clk_i) begin
    if (host_we_i) begin
      unique case (host_sel_i)
        SpCode:   code_q[host_addr_i[Cw-1:0]] <= host_data_i[31:0];
        SpLayer:  desc_q[host_addr_i[$clog2(MaxL * LdFields)-1:0]] <= host_data_i[31:0];
        SpCfg:    cfg_q[host_addr_i[3:0]] <= host_data_i;
        SpRate:   rate_q[host_addr_i[$clog2(MaxP * MaxIn)-1:0]] <= host_data_i[31:0];
        SpSample: begin
          sid_q[host_addr_i[Pw-1:0]]   <= host_data_i[31:0];
          delta_q[host_addr_i[Pw-1:0]] <= host_data_i[47:32];
        end
        default: ;
      endcase
    end
  end

  // ---------------------------------------------------------------- configuration
  logic [31:0] seed;
  logic        coding;
  logic [63:0] tau;
  logic [15:0] n_in;
  logic [5:0]  vbits;
  logic [15:0] n_rays, spr;
  logic [15:0] n_p;
  logic [6:0]  cores, lanes, elanes;
  logic [7:0]  wf, vm;

  assign seed   = cfg_q[CfgSeed][31:0];
  assign coding = cfg_q[CfgCoding][0];
  assign tau    = cfg_q[CfgTau];
  assign n_in   = cfg_q[CfgNin][15:0];
  assign vbits  = cfg_q[CfgVbits][5:0];
  assign n_rays = cfg_q[CfgRays][15:0];
  assign spr    = cfg_q[CfgSpr][15:0];
  assign n_p    = 16'(32'(n_rays) * 32'(spr));
  assign cores  = cfg_q[CfgCores][6:0];
  assign lanes  = cfg_q[CfgLanes][6:0];
  assign elanes = cfg_q[CfgEncLanes][6:0];
  assign wf     = cfg_q[CfgWf][7:0];
  assign vm     = cfg_q[CfgVm][7:0];

  // ---------------------------------------------------------------- architectural state
  state_e        st_d, st_q;
  logic [Cw-1:0] pc_d, pc_q;
  logic [15:0]   t_d, t_q, tend_d, tend_q;
  logic [Lw-1:0] lay_d, lay_q;          // current layer (LAYER) or ETS layer
  logic [Pw-1:0] p_d, p_q;              // current sample
  logic [15:0]   k_d, k_q;              // current chunk
  logic [15:0]   i0_d, i0_q;            // ENC: first input of the group
  logic [7:0]    beat_d, beat_q;        // beat inside a weight fetch / vmem access
  logic [1:0]    seg_d, seg_q;          // scan cursor
  logic [15:0]   pos_d, pos_q;
  logic [15:0]   row_d, row_q;          // weight row of the spike being fetched
  logic          neg_d, neg_q;
  logic [15:0]   rpos_d, rpos_q;        // ETS: position inside the ray
  logic [15:0]   ek_d, ek_q;            // ETS: chunk, core, lane of the observed neuron
  logic [5:0]    ec_d, ec_q, el_d, el_q;
  logic [MaxN-1:0] pend_d, pend_q;      // spikes of the current sample, current layer
  logic [MaxP-1:0] active_q;
  logic [15:0]   tact_q [MaxP];
  logic [MaxP-1:0] tact_valid_q;        // flash clear of t_act (CLR)
  logic [31:0]   encacc_q [MaxP * MaxIn];
  logic [MaxP*MaxIn-1:0] encacc_valid_q;  // flash clear of the encoder accumulators
  logic [CntNum-1:0][63:0] cnt_q;
  logic [MaxL-1:0][63:0]   lspk_q;
  logic [MaxL-1:0][63:0]   lac_q;

  // Updates of the big per-sample arrays, as write enables (no whole-array copies).
  logic          clr;                   // CLR
  logic          act_we;                // active[p_q] <= act_wd
  logic          act_wd;
  logic          tact_we;               // t_act[p_q] <= t_q
  logic          enc_we;                // encoder accumulators of the group
  logic [63:0]   cnt_inc [CntNum];
  logic [63:0]   lspk_inc, lac_inc;

  // ---------------------------------------------------------------- decode
  logic [31:0] instr;
  logic [5:0]  op;
  assign instr = code_q[pc_q];
  assign op    = instr[31:26];

  // Current layer descriptor.
  function automatic logic [31:0] ld(input logic [Lw-1:0] l, input int f);
    return desc_q[32'(l) * LdFields + f];
  endfunction

  logic        l_is_out;
  logic [15:0] l_nout, l_nc, l_chunks;
  logic [5:0]  l_thr;
  logic [31:0] l_wbase, l_bbase, l_vbase;
  assign l_is_out = ld(lay_q, LdKind) == 32'd1;
  assign l_nout   = 16'(ld(lay_q, LdNout));
  assign l_thr    = 6'(ld(lay_q, LdThr));
  assign l_nc     = 16'(ld(lay_q, LdNc));
  assign l_chunks = 16'(ld(lay_q, LdChunks));
  assign l_wbase  = ld(lay_q, LdWBase);
  assign l_bbase  = ld(lay_q, LdBBase);
  assign l_vbase  = ld(lay_q, LdVBase);

  always_comb begin
    sb_n_src_o = 3'(ld(lay_q, LdNsrc));
    for (int s = 0; s < 4; s++) begin
      sb_src_kind_o[s]  = 1'(ld(lay_q, LdSeg + 5 * s));
      sb_src_layer_o[s] = Lw'(ld(lay_q, LdSeg + 5 * s + 1));
      sb_src_begin_o[s] = 16'(ld(lay_q, LdSeg + 5 * s + 2));
      sb_src_n_o[s]     = 16'(ld(lay_q, LdSeg + 5 * s + 3));
    end
  end

  // First active sample at or after `from` (the packet order of docs/isa.md).
  function automatic logic [Pw:0] next_active(input logic [MaxP-1:0] act, input logic [15:0] np,
                                               input logic [Pw:0] from);
    logic [Pw:0] r;
    r = (Pw + 1)'(MaxP);  // none
    for (int q = MaxP - 1; q >= 0; q--) begin
      if (act[q] && 32'(q) >= 32'(from) && 32'(q) < 32'(np)) r = (Pw + 1)'(q);
    end
    return r;
  endfunction

  logic [Pw:0] first_act, next_act;
  assign first_act = next_active(active_q, n_p, '0);
  assign next_act  = next_active(active_q, n_p, (Pw + 1)'(p_q) + 1'b1);

  // Lanes that hold a neuron in chunk k_q: core c, lane n -> neuron c*nc + k*lanes + n.
  always_comb begin
    for (int c = 0; c < NCores; c++) begin
      for (int n = 0; n < NLanes; n++) begin
        core_valid_o[c * NLanes + n] = 32'(n) < 32'(lanes) && 32'(c) < 32'(cores) &&
                             32'(k_q) * 32'(lanes) + 32'(n) < 32'(l_nc) &&
                             32'(c) * 32'(l_nc) + 32'(k_q) * 32'(lanes) + 32'(n) < 32'(l_nout);
      end
    end
  end

  // Encoder group.
  logic [ELanes-1:0] enc_valid;
  logic              enc_last;
  always_comb begin
    for (int e = 0; e < ELanes; e++) begin
      enc_valid[e] = 32'(e) < 32'(elanes) && 32'(i0_q) + 32'(e) < 32'(n_in);
      enc_rate_o[e] = '0;
      enc_acc_o[e]  = '0;
      if (32'(i0_q) + 32'(e) < MaxIn) begin
        enc_rate_o[e] = rate_q[32'(p_q) * MaxIn + 32'(i0_q) + 32'(e)];
        if (encacc_valid_q[32'(p_q) * MaxIn + 32'(i0_q) + 32'(e)]) begin
          enc_acc_o[e] = encacc_q[32'(p_q) * MaxIn + 32'(i0_q) + 32'(e)];
        end
      end
    end
  end
  assign enc_last     = 32'(i0_q) + 32'(elanes) >= 32'(n_in);
  assign enc_coding_o = coding;
  assign enc_seed_o   = seed;
  assign enc_sid_o    = sid_q[p_q];
  assign enc_t_o      = t_q;
  assign enc_i0_o     = i0_q;

  // Popcounts of the write-back.
  logic [15:0] n_valid, n_fire, n_sat;
  logic [MaxN-1:0] pend_wb;
  logic            fire_cn;
  always_comb begin
    fire_cn = 1'b0;
    n_valid = '0;
    n_fire  = '0;
    n_sat   = '0;
    pend_wb = pend_q;
    for (int c = 0; c < NCores; c++) begin
      for (int n = 0; n < NLanes; n++) begin
        n_valid = n_valid + 16'(core_valid_o[c * NLanes + n]);
        n_fire  = n_fire + 16'(core_fire_i[c * NLanes + n] && !l_is_out);
        n_sat   = n_sat + 16'(core_sat_i[c * NLanes + n]);
        fire_cn = core_fire_i[c * NLanes + n];  // (a temporary: Icarus cannot index ports in a condition)
        if (fire_cn && !l_is_out &&
            32'(c) * 32'(l_nc) + 32'(k_q) * 32'(lanes) + 32'(n) < MaxN) begin
          pend_wb[32'(c) * 32'(l_nc) + 32'(k_q) * 32'(lanes) + 32'(n)] = 1'b1;
        end
      end
    end
  end

  // ---------------------------------------------------------------- the sequencer
  logic [15:0] ets_n;
  logic [15:0] ets_nc, ets_j;
  assign ets_n  = 16'(instr[7:0]);
  assign ets_nc = 16'(ld(Lw'(instr[15:8]), LdNc));
  assign ets_j  = ets_n - 16'((32'(ets_n) / 32'(ets_nc)) * 32'(ets_nc));  // n mod nc

  always_comb begin
    st_d   = st_q;
    pc_d   = pc_q;
    t_d    = t_q;
    tend_d = tend_q;
    lay_d  = lay_q;
    p_d    = p_q;
    k_d    = k_q;
    i0_d   = i0_q;
    beat_d = beat_q;
    seg_d  = seg_q;
    pos_d  = pos_q;
    row_d  = row_q;
    neg_d  = neg_q;
    rpos_d = rpos_q;
    ek_d   = ek_q;
    ec_d   = ec_q;
    el_d   = el_q;
    pend_d = pend_q;
    clr     = 1'b0;
    act_we  = 1'b0;
    act_wd  = 1'b0;
    tact_we = 1'b0;
    enc_we  = 1'b0;
    for (int i = 0; i < CntNum; i++) cnt_inc[i] = '0;
    lspk_inc = '0;
    lac_inc  = '0;
    core_chunk_clear_o = 1'b0;
    core_add_o         = 1'b0;
    core_wb_o          = 1'b0;
    sb_enc_we_o        = 1'b0;
    sb_lay_we_o        = 1'b0;
    sb_lay_spk_o       = pend_wb;
    sb_cur_seg_o       = seg_q;
    sb_cur_pos_o       = pos_q;
    ets_step_o         = 1'b0;

    if (st_q != StIdle && st_q != StDone) cnt_inc[CntCycles] = 64'd1;

    unique case (st_q)
      StIdle, StDone: begin
        if (start_i) begin
          st_d = StIssue;
          pc_d = '0;
        end
      end

      StIssue: begin
        pc_d = pc_q + 1'b1;
        unique case (op)
          OpHalt: st_d = StDone;
          OpClr: begin
            clr    = 1'b1;
            t_d    = 16'd1;
            tend_d = 16'd0;
          end
          OpSett: begin
            t_d    = 16'(instr[25:13]);
            tend_d = 16'(instr[12:0]);
          end
          OpLoop: begin
            t_d = t_q + 16'd1;
            if (t_q + 16'd1 <= tend_q) pc_d = Cw'(instr[15:0]);
          end
          OpEnc: begin
            if (first_act != (Pw + 1)'(MaxP)) begin
              st_d = StEnc;
              p_d  = Pw'(first_act);
              i0_d = '0;
            end
          end
          OpLayer: begin
            lay_d = Lw'(instr[7:0]);
            if (first_act != (Pw + 1)'(MaxP)) begin
              st_d   = StChunk;
              p_d    = Pw'(first_act);
              k_d    = '0;
              pend_d = '0;
            end
          end
          OpEts: begin
            lay_d  = Lw'(instr[15:8]);
            ec_d   = 6'(32'(ets_n) / 32'(ets_nc));  // division by small runtime values, at issue
            ek_d   = 16'(ets_j / 16'(lanes));
            el_d   = 6'(ets_j % 16'(lanes));
            p_d    = '0;
            rpos_d = '0;
            if (n_p != 16'd0) st_d = StEts;
          end
          default: ;  // NOP
        endcase
      end

      StEnc: begin
        cnt_inc[CntBusyEnc] = 64'd1;
        sb_enc_we_o = 1'b1;
        enc_we      = coding;
        for (int e = 0; e < ELanes; e++) begin
          cnt_inc[CntInSpikes] = cnt_inc[CntInSpikes] + 64'(enc_valid[e] && enc_fire_i[e]);
          cnt_inc[CntRng]      = cnt_inc[CntRng] + 64'(enc_valid[e] && !coding);
        end
        i0_d = i0_q + 16'(elanes);
        if (enc_last) begin
          tact_we = 1'b1;
          cnt_inc[CntSteps] = 64'd1;
          i0_d = '0;
          if (next_act == (Pw + 1)'(MaxP)) begin
            st_d = StIssue;
          end else begin
            p_d = Pw'(next_act);
          end
        end
      end

      StChunk: begin
        cnt_inc[CntBusyCore] = 64'd1;
        core_chunk_clear_o = 1'b1;
        sb_cur_seg_o = '0;
        sb_cur_pos_o = sb_src_begin_o[0];
        beat_d = '0;
        if (sb_found_i) begin
          st_d  = StSpk;
          seg_d = sb_found_seg_i;
          pos_d = sb_found_idx_i + 16'd1;
          row_d = 16'(ld(lay_q, LdSeg + 5 * 32'(sb_found_seg_i) + 4)) + sb_found_idx_i -
                  sb_src_begin_o[sb_found_seg_i];
          neg_d = sb_found_neg_i;
        end else begin
          st_d = StWb;
        end
      end

      StSpk: begin
        cnt_inc[CntBusyCore] = 64'd1;
        beat_d = beat_q + 8'd1;
        if (beat_q + 8'd1 >= wf) begin
          core_add_o = 1'b1;
          cnt_inc[CntStWf] = 64'(wf) - 64'd1;
          if (k_q == 16'd0) begin
            cnt_inc[CntAc]    = 64'(l_nout);
            cnt_inc[CntWReads] = 64'(l_nout);
            lac_inc = 64'(l_nout);
          end
          beat_d = '0;
          if (sb_found_i) begin
            seg_d = sb_found_seg_i;
            pos_d = sb_found_idx_i + 16'd1;
            row_d = 16'(ld(lay_q, LdSeg + 5 * 32'(sb_found_seg_i) + 4)) + sb_found_idx_i -
                    sb_src_begin_o[sb_found_seg_i];
            neg_d = sb_found_neg_i;
          end else begin
            st_d = StWb;
          end
        end
      end

      StWb: begin
        cnt_inc[CntBusyCore] = 64'd1;
        beat_d = beat_q + 8'd1;
        if (beat_q + 8'd1 >= vm) begin
          beat_d    = '0;
          core_wb_o = 1'b1;
          cnt_inc[CntStBank]  = 64'(vm) - 64'd1;
          cnt_inc[CntVReads]  = 64'(n_valid);
          cnt_inc[CntVWrites] = 64'(n_valid);
          cnt_inc[CntBias]    = 64'(n_valid);
          cnt_inc[CntSat]     = 64'(n_sat);
          cnt_inc[CntSpikes]  = 64'(n_fire);
          lspk_inc = 64'(n_fire);
          pend_d = pend_wb;
          if (k_q + 16'd1 < l_chunks) begin
            k_d  = k_q + 16'd1;
            st_d = StChunk;
          end else begin
            sb_lay_we_o = !l_is_out;
            k_d    = '0;
            pend_d = '0;
            if (next_act == (Pw + 1)'(MaxP)) begin
              st_d = StIssue;
            end else begin
              p_d  = Pw'(next_act);
              st_d = StChunk;
            end
          end
        end
      end

      StEts: begin
        cnt_inc[CntBusyEts] = 64'd1;
        cnt_inc[CntStEts]   = 64'd1;
        ets_step_o = 1'b1;
        if (active_q[p_q]) begin
          act_we = ets_stop_i;
          act_wd = 1'b0;
          cnt_inc[CntEtsStop] = 64'(ets_stop_i);
          cnt_inc[CntEtsCont] = 64'(!ets_stop_i);
        end
        rpos_d = (rpos_q + 16'd1 >= spr) ? 16'd0 : rpos_q + 16'd1;
        p_d = p_q + 1'b1;
        if (32'(p_q) + 32'd1 >= 32'(n_p)) begin
          st_d = StIssue;
          p_d  = '0;
        end
      end

      default: st_d = StIdle;
    endcase
  end

  // ---------------------------------------------------------------- registers
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      st_q   <= StIdle;
      pc_q   <= '0;
      t_q    <= '0;
      tend_q <= '0;
      lay_q  <= '0;
      p_q    <= '0;
      k_q    <= '0;
      i0_q   <= '0;
      beat_q <= '0;
      seg_q  <= '0;
      pos_q  <= '0;
      row_q  <= '0;
      neg_q  <= 1'b0;
      rpos_q <= '0;
      ek_q   <= '0;
      ec_q   <= '0;
      el_q   <= '0;
      pend_q <= '0;
      active_q <= '0;
    end else begin
      st_q   <= st_d;
      pc_q   <= pc_d;
      t_q    <= t_d;
      tend_q <= tend_d;
      lay_q  <= lay_d;
      p_q    <= p_d;
      k_q    <= k_d;
      i0_q   <= i0_d;
      beat_q <= beat_d;
      seg_q  <= seg_d;
      pos_q  <= pos_d;
      row_q  <= row_d;
      neg_q  <= neg_d;
      rpos_q <= rpos_d;
      ek_q   <= ek_d;
      ec_q   <= ec_d;
      el_q   <= el_d;
      pend_q <= pend_d;
      if (clr) begin
        active_q <= '1;
      end else if (act_we) begin
        active_q[p_q] <= act_wd;
      end
    end
  end

  // Per-sample arrays: words plus flash-cleared valid bits (CLR), invalid words read as 0.
  always_ff @(posedge clk_i) begin
    if (tact_we) tact_q[p_q] <= t_q;
    for (int e = 0; e < ELanes; e++) begin
      if (enc_we && enc_valid[e] && 32'(i0_q) + 32'(e) < MaxIn) begin
        encacc_q[32'(p_q) * MaxIn + 32'(i0_q) + 32'(e)] <= enc_acc_i[e];
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      tact_valid_q   <= '0;
      encacc_valid_q <= '0;
    end else if (clr) begin
      tact_valid_q   <= '0;
      encacc_valid_q <= '0;
    end else begin
      if (tact_we) tact_valid_q[p_q] <= 1'b1;
      for (int e = 0; e < ELanes; e++) begin
        if (enc_we && enc_valid[e] && 32'(i0_q) + 32'(e) < MaxIn) begin
          encacc_valid_q[32'(p_q) * MaxIn + 32'(i0_q) + 32'(e)] <= 1'b1;
        end
      end
    end
  end

  // Counters: cleared by start, one increment vector per cycle.
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      cnt_q  <= '0;
      lspk_q <= '0;
      lac_q  <= '0;
    end else if (start_i && (st_q == StIdle || st_q == StDone)) begin
      cnt_q  <= '0;
      lspk_q <= '0;
      lac_q  <= '0;
    end else begin
      for (int i = 0; i < CntNum; i++) cnt_q[i] <= cnt_q[i] + cnt_inc[i];
      lspk_q[lay_q] <= lspk_q[lay_q] + lspk_inc;
      lac_q[lay_q]  <= lac_q[lay_q] + lac_inc;
    end
  end

  // ---------------------------------------------------------------- outputs
  assign busy_o = st_q != StIdle && st_q != StDone;
  assign done_o = st_q == StDone;

  assign sb_clr_o       = clr;
  assign sb_p_o         = p_q;
  assign sb_enc_valid_o = enc_valid;
  assign sb_lay_l_o     = lay_q;

  assign ets_ray_start_o = rpos_q == 16'd0;
  assign ets_active_o    = active_q[p_q];
  assign ets_delta_o     = delta_q[p_q];
  assign ets_tau_o       = tau;
  assign ets_core_o      = ec_q;
  assign ets_lane_o      = el_q;

  assign core_clr_o       = clr;
  assign core_neg_o       = neg_q;
  assign core_is_out_o    = l_is_out;
  assign core_vmem_bits_o = vbits;
  assign core_thr_exp_o   = l_thr;
  assign core_waddr_o     = WAw'(l_wbase + 32'(row_q) * 32'(l_chunks) + 32'(k_q));
  assign core_baddr_o     = BAw'(l_bbase + 32'(k_q));

  always_comb begin
    if (st_q == StEts) begin
      core_vaddr_o = VAw'(l_vbase + 32'(p_q) * 32'(l_chunks) + 32'(ek_q));
    end else if (busy_o) begin
      core_vaddr_o = VAw'(l_vbase + 32'(p_q) * 32'(l_chunks) + 32'(k_q));
    end else begin
      core_vaddr_o = VAw'(host_raddr_i[19:0]);  // host read-back of acc / vmem
    end
  end

  always_comb begin
    host_rdata_o = '0;
    unique case (host_rsel_i)
      RdStatus:   host_rdata_o = {62'd0, busy_o, done_o};
      RdCounter:  host_rdata_o = (host_raddr_i < CntNum) ? cnt_q[host_raddr_i[4:0]] : '0;
      RdTact:     host_rdata_o = tact_valid_q[host_raddr_i[Pw-1:0]] ?
                               64'(tact_q[host_raddr_i[Pw-1:0]]) : '0;
      RdActive:   host_rdata_o = 64'(active_q[host_raddr_i[Pw-1:0]]);
      RdLayerCnt: host_rdata_o = host_raddr_i[0] ? lac_q[host_raddr_i[Lw:1]]
                                                 : lspk_q[host_raddr_i[Lw:1]];
      default: ;
    endcase
  end

endmodule
