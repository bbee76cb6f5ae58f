// The ISA controller/decoder (docs/isa.md) and the sequencer of the cycle model in
// docs/architecture.md (v1 and v1.1). It holds the code memory, the layer descriptors, the
// configuration, the per-sample registers (active, t_act, sample_id, delta, input rates,
// encoder accumulators) and the performance counters. Per executed instruction one issue
// cycle (StIssue), then
//   ENC  : ceil(n_in / E) cycles per active sample                        (StEnc)
//   LAYER: per active sample, max over cores of the core's step T_c        (StStep)
//   ETS  : ceil(R / L) * S cycles, L rays at a time                        (StEts)
// Windows (docs/isa.md, "Windows"): WIN sets win (steps) and the batch B; ENC then runs
// (sample, slot) pairs, the sample outermost; an event-order LAYER runs (slot, sample) steps,
// the slot outermost; a time_batched LAYER runs one step per non-empty batch of B packet
// samples, handing the cores the batch's active-sample list.
module snpu_ctrl #(
  parameter int NCores  = 2,
  parameter int ELanes  = 4,
  parameter int NEts    = 1,
  parameter int MaxP    = 64,
  parameter int MaxL    = 8,
  parameter int MaxIn   = 64,
  parameter int MaxCode = 256,
  parameter int VDepth  = 1024,
  parameter int WMax    = 8,     // spike-buffer slots: the largest window
  parameter int SMax    = 8,     // samples of a time_batched batch (S <= SMax, the sample list)
  // 0: the event model (rtl/CMakeLists.txt): no windows, every LAYER in the event order; WIN
  // is then a NOP (the harness runs programs with WIN on the windowed model only).
  parameter bit Windows = 1'b1,
  localparam int Pw  = $clog2(MaxP),
  localparam int Kw  = WMax > 1 ? $clog2(WMax) : 1,
  localparam int BIw = SMax > 1 ? $clog2(SMax) : 1,  // the batch index
  localparam int Lw  = $clog2(MaxL),
  localparam int Cw  = $clog2(MaxCode),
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
  output logic [31:0]                       sb_tag_o,         // the window's tag (CLR, SETT, LOOP)
  output logic [Pw-1:0]                     sb_p_o,
  output logic [Kw-1:0]                     sb_k_o,           // the window slot of the step
  output logic                              sb_enc_we_o,
  output logic [ELanes-1:0]                 sb_enc_valid_o,
  output logic [Lw-1:0]                     sb_lay_o,         // the layer the router delivers
  output logic                              sb_union_o,       // first cycle of a batch step
  // Windows: the loop order of the layer (1 time_batched), the window's steps, the batch's
  // active samples (count and list), broadcast to the spike buffer and the cores.
  output logic                              tb_o,
  output logic [15:0]                       win_o,
  output logic [15:0]                       bs_o,
  output logic [SMax-1:0][Pw-1:0]           bl_o,
  output logic [3:0]                        sb_src_kind_o,
  output logic [3:0][Lw-1:0]                sb_src_layer_o,
  // Layer step, broadcast to the cores.
  output logic                              core_clr_o,
  output logic                              core_start_o,
  output logic [NCores-1:0][15:0]           core_base_o,
  output logic [NCores-1:0][15:0]           core_m_o,
  output logic [6:0]                        core_lanes_o,
  output logic [15:0]                       core_chunks0_o,
  output logic [31:0]                       core_wbase_o,
  output logic [31:0]                       core_bbase_o,
  output logic [31:0]                       core_vbase_o,
  output logic [15:0]                       core_p_o,
  output logic                              core_is_out_o,
  output logic                              core_sgn_o,        // signed IF layer (LdKind bit 8)
  output logic [5:0]                        core_vmem_bits_o,
  output logic [5:0]                        core_thr_exp_o,
  output logic [5:0]                        core_wbits_o,      // weight width in the macro
  output logic [15:0]                       core_wbeat_bits_o, // one word of every bank
  output logic [1:0]                        core_vports_o,
  output logic [1:0]                        rt_topo_o,         // router straps
  output logic [3:0]                        rt_hop_regs_o,
  output logic [6:0]                        rt_cores_o,
  output logic [15:0]                       core_depth_o,
  output logic [15:0]                       core_par_o,        // P, Pu (windowed model only)
  output logic [15:0]                       core_upd_o,
  output logic [2:0]                        core_n_src_o,
  output logic [3:0][15:0]                  core_src_begin_o,
  output logic [3:0][15:0]                  core_src_n_o,
  output logic [3:0][15:0]                  core_src_row_o,
  input  logic [NCores-1:0]                 core_busy_i,
  input  logic [NCores-1:0]                 core_last_i,
  input  logic [NCores-1:0]                 core_add0_i,
  input  logic [15:0]                       core_grp0_i,      // core 0's spikes of a time_batched add
  input  logic [NCores-1:0][15:0]           core_n_wb_i,
  input  logic [NCores-1:0][15:0]           core_n_ld_i,      // time_batched: membrane loads,
  input  logic [NCores-1:0][15:0]           core_n_tbwb_i,    // write-backs, bias reads,
  input  logic [NCores-1:0][15:0]           core_n_breg_i,    // weight-row loads, adds and
  input  logic [NCores-1:0][15:0]           core_n_wrow_i,    // neuron updates of the cycle
  input  logic [NCores-1:0][15:0]           core_n_add_i,     // (lanes each)
  input  logic [NCores-1:0][15:0]           core_n_upd_i,
  input  logic [NCores-1:0][15:0]           core_n_sat_i,
  input  logic [NCores-1:0][15:0]           core_n_fire_i,
  input  logic [NCores-1:0][15:0]           core_st_wf_i,
  input  logic [NCores-1:0][15:0]           core_st_bank_i,
  input  logic [NCores-1:0][15:0]           core_st_fifo_i,
  input  logic [NCores-1:0][15:0]           core_st_drain_i,
  input  logic [NCores-1:0][15:0]           core_fired_i,
  // ETS lanes.
  output logic [NEts-1:0]                   ets_step_o,
  output logic                              ets_ray_start_o,
  output logic [NEts-1:0]                   ets_active_o,
  output logic [NEts-1:0][15:0]             ets_delta_o,
  output logic [63:0]                       ets_tau_o,
  output logic [5:0]                        ets_core_o,
  output logic [5:0]                        ets_lane_o,
  output logic [NEts-1:0][VAw-1:0]          ets_vaddr_o,
  input  logic [NEts-1:0]                   ets_stop_i,
  // Host read-back address of the vmem banks.
  output logic [VAw-1:0]                    host_vaddr_o
);

  import snpu_pkg::*;

  typedef enum logic [2:0] {
    StIdle, StIssue, StEnc, StStep, StEts, StDone
  } state_e;

  // ---------------------------------------------------------------- host-written memories
  logic [31:0] code_q  [MaxCode];
  logic [31:0] desc_q  [MaxL * LdFields];
  logic [63:0] cfg_q   [32];
  logic [31:0] rate_q  [MaxP * MaxIn];
  logic [31:0] sid_q   [MaxP];
  logic [15:0] delta_q [MaxP];

  always_ff @(posedge clk_i) begin
    if (host_we_i) begin
      unique case (host_sel_i)
        SpCode:   code_q[host_addr_i[Cw-1:0]] <= host_data_i[31:0];
        SpLayer:  desc_q[host_addr_i[$clog2(MaxL * LdFields)-1:0]] <= host_data_i[31:0];
        SpCfg:    cfg_q[host_addr_i[4:0]] <= host_data_i;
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
  logic [15:0] n_rays, spr, n_p;
  logic [6:0]  cores, lanes, elanes, etslanes;
  logic [5:0]  wbits;
  logic [15:0] wwidth, wbanks;
  logic [15:0] depth;

  assign seed     = cfg_q[CfgSeed][31:0];
  assign coding   = cfg_q[CfgCoding][0];
  assign tau      = cfg_q[CfgTau];
  assign n_in     = cfg_q[CfgNin][15:0];
  assign vbits    = cfg_q[CfgVbits][5:0];
  assign n_rays   = cfg_q[CfgRays][15:0];
  assign spr      = cfg_q[CfgSpr][15:0];
  assign n_p      = 16'(32'(n_rays) * 32'(spr));
  assign cores    = cfg_q[CfgCores][6:0];
  assign lanes    = cfg_q[CfgLanes][6:0];
  assign elanes   = cfg_q[CfgEncLanes][6:0];
  assign wbits    = cfg_q[CfgWBits][5:0];
  assign wwidth   = cfg_q[CfgWWidth][15:0];
  assign wbanks   = cfg_q[CfgWBanks][15:0];
  assign depth    = cfg_q[CfgDepth][15:0];
  assign etslanes = cfg_q[CfgEtsLanes][6:0];

  // ---------------------------------------------------------------- architectural state
  state_e        st_d, st_q;
  logic [Cw-1:0] pc_d, pc_q;
  logic [15:0]   t_d, t_q, tend_d, tend_q;
  logic [Lw-1:0] lay_d, lay_q;          // current layer (LAYER) or ETS layer
  logic [Pw-1:0] p_d, p_q;              // current sample (ENC, LAYER)
  logic [15:0]   i0_d, i0_q;            // ENC: first input of the group
  logic [15:0]   eg_d, eg_q;            // ETS: first ray of the group
  logic [15:0]   ek_d, ek_q;            // ETS: sample inside the rays
  logic [15:0]   ech_d, ech_q;          // ETS: chunk, core, lane of the observed neuron
  logic [5:0]    ec_d, ec_q, el_d, el_q;
  logic [MaxP-1:0] active_d, active_q;
  typedef struct packed {
    logic [15:0] win;    // steps of the window (1 outside one)
    logic [15:0] batch;  // WIN's sample batch B
    logic        inwin;  // between WIN and LOOP
    logic [15:0] k;      // window slot of the ENC / event LAYER step
    logic        tb;     // the LAYER runs time_batched
    logic [31:0] tag;    // window tag of the spike buffer's vectors
    logic [Pw:0] fa;     // the LAYER's first active sample
    logic [31:0] b0;     // first packet sample of the current batch
  } winr_t;
  winr_t         wr_d, wr_q;
  // The window as the datapath sees it: constants in the event model (Windows = 0).
  logic          tb_on;                 // the LAYER runs time_batched
  logic [15:0]   wk, wwin;              // window slot, steps of the window
  assign tb_on = Windows && wr_q.tb;
  assign wk    = Windows ? wr_q.k : 16'd0;
  assign wwin  = Windows ? wr_q.win : 16'd1;
  logic          tbf_d, tbf_q;          // the first cycle of a batch step
  logic          mk_list;               // a batch starts: form its list from wr_d.b0
  logic [SMax-1:0][Pw-1:0] bl_d, bl_q;  // the batch's active samples
  logic [15:0]   bs_d, bs_q;            // and their number S
  logic [15:0]   tact_q [MaxP];
  logic [MaxP-1:0] tact_valid_q;        // flash clear of t_act (CLR)
  logic [31:0]   encacc_q [MaxP * MaxIn];
  logic [MaxP*MaxIn-1:0] encacc_valid_q;  // flash clear of the encoder accumulators
  logic [CntNum-1:0][63:0] cnt_q;
  logic [MaxL-1:0][63:0]   lspk_q;
  logic [MaxL-1:0][63:0]   lac_q;
  logic [NCores-1:0][63:0] cbusy_q;

  logic          clr;
  logic          tact_we;
  logic          enc_we;
  logic [63:0]   cnt_inc [CntNum];
  logic [63:0]   lspk_inc, lac_inc;

  // ---------------------------------------------------------------- decode
  logic [31:0] instr;
  logic [5:0]  op;
  assign instr = code_q[pc_q];
  assign op    = instr[31:26];

  // The descriptor in use: the one being issued, else the current one.
  logic [Lw-1:0] lay_sel;
  always_comb begin
    lay_sel = lay_q;
    if (st_q == StIssue) lay_sel = (op == OpEts) ? Lw'(instr[15:8]) : Lw'(instr[7:0]);
  end

  function automatic logic [31:0] ld(input logic [Lw-1:0] l, input int f);
    return desc_q[32'(l) * LdFields + f];
  endfunction

  // LdKind is the file's descriptor word 0: kind in bits 7:0, the signed flag in bit 8
  // (docs/isa.md, "Signed IF layers"; a program property, not a cycle count).
  logic        l_is_out, l_sgn;
  logic [15:0] l_nout, l_nc, l_chunks;
  logic [8:0]  l_kind;
  assign l_kind   = 9'(ld(lay_sel, LdKind));
  assign l_is_out = l_kind[7:0] == 8'd1;
  assign l_sgn    = l_kind[8] && !l_is_out;
  assign l_nout   = 16'(ld(lay_sel, LdNout));
  assign l_nc     = 16'(ld(lay_sel, LdNc));
  assign l_chunks = 16'(ld(lay_sel, LdChunks));

  assign core_lanes_o     = lanes;
  assign core_chunks0_o   = l_chunks;
  assign core_wbase_o     = ld(lay_sel, LdWBase);
  assign core_bbase_o     = ld(lay_sel, LdBBase);
  assign core_vbase_o     = ld(lay_sel, LdVBase);
  assign core_p_o         = 16'(p_q);
  assign core_is_out_o    = l_is_out;
  assign core_sgn_o       = l_sgn;
  assign core_vmem_bits_o = vbits;
  assign core_thr_exp_o   = 6'(ld(lay_sel, LdThr));
  assign core_wbits_o      = wbits;
  assign core_wbeat_bits_o = 16'(32'(wwidth) * 32'(wbanks));
  assign core_vports_o     = cfg_q[CfgVPorts][1:0];
  assign rt_topo_o         = cfg_q[CfgTopo][1:0];
  assign rt_hop_regs_o     = cfg_q[CfgHopRegs][3:0];
  assign rt_cores_o        = cores;
  assign core_depth_o     = depth;
  assign core_par_o       = Windows ? cfg_q[CfgPar][15:0] : 16'd1;
  assign core_upd_o       = Windows ? cfg_q[CfgUpd][15:0] : 16'd1;
  assign core_n_src_o     = 3'(ld(lay_sel, LdNsrc));

  always_comb begin
    for (int s = 0; s < 4; s++) begin
      sb_src_kind_o[s]    = 1'(ld(lay_sel, LdSeg + 5 * s));
      sb_src_layer_o[s]   = Lw'(ld(lay_sel, LdSeg + 5 * s + 1));
      core_src_begin_o[s] = 16'(ld(lay_sel, LdSeg + 5 * s + 2));
      core_src_n_o[s]     = 16'(ld(lay_sel, LdSeg + 5 * s + 3));
      core_src_row_o[s]   = 16'(ld(lay_sel, LdSeg + 5 * s + 4));
    end
    // docs/architecture.md, Mapping: core c owns [c*n_c, min((c+1)*n_c, n_out)).
    for (int c = 0; c < NCores; c++) begin
      core_base_o[c] = 16'(32'(c) * 32'(l_nc));
      core_m_o[c]    = '0;
      if (32'(c) < 32'(cores) && 32'(c) * 32'(l_nc) < 32'(l_nout)) begin
        core_m_o[c] = (32'(l_nout) - 32'(c) * 32'(l_nc) < 32'(l_nc)) ?
                      16'(32'(l_nout) - 32'(c) * 32'(l_nc)) : l_nc;
      end
    end
  end

  // First active sample at or after `from` (the packet order of docs/isa.md): word by word,
  // the candidates [from, np) of one 64-bit word, then its find-first-set (snpu_pkg::ffs64);
  // no work after the first hit.
  localparam int AW = ((MaxP + 63) / 64) * 64;
  function automatic logic [Pw:0] next_active(input logic [MaxP-1:0] act, input logic [15:0] np,
                                               input logic [Pw:0] from);
    logic [AW-1:0] a;
    logic [Pw:0]   r;
    logic [63:0]   wd;
    logic [31:0]   lw, hw;
    logic          found;
    a = AW'(act);
    r = (Pw + 1)'(MaxP);  // none
    found = 1'b0;
    for (int w = 0; w < AW / 64; w++) begin
      if (!found && 32'(np) > 32'(w * 64) && 32'(from) < 32'(w * 64 + 64)) begin
        lw = 32'(from) > 32'(w * 64) ? 32'(from) - 32'(w * 64) : 32'd0;
        hw = 32'(np) - 32'(w * 64);
        wd = a[w*64 +: 64] & (64'hFFFF_FFFF_FFFF_FFFF << lw);
        if (hw < 32'd64) wd = wd & ((64'd1 << hw) - 64'd1);
        if (wd != 64'd0) begin
          found = 1'b1;
          r = (Pw + 1)'(32'(w) * 64 + 32'(ffs64(wd)));
        end
      end
    end
    return r;
  endfunction

  // Searched only in the states that use them (an issue; the end of a sample's ENC or step;
  // the end of a batch: the first active sample after it).
  logic [Pw:0]  first_act, next_act;
  logic [31:0]  bnext, bdiv;
  assign bdiv  = wr_q.batch == 16'd0 ? 32'd1 : 32'(wr_q.batch);
  assign bnext = wr_q.b0 + bdiv;
  always_comb begin
    first_act = (Pw + 1)'(MaxP);
    next_act  = (Pw + 1)'(MaxP);
    if (st_q == StIssue) first_act = next_active(active_q, n_p, '0);
    if (st_q == StEnc || (st_q == StStep && !tb_on)) begin
      next_act = next_active(active_q, n_p, (Pw + 1)'(p_q) + 1'b1);
    end
    if (st_q == StStep && tb_on && bnext < 32'(n_p)) next_act = next_active(active_q, n_p, (Pw + 1)'(bnext));
  end

  // The active samples among packet samples [b0, b0 + B) of a batch that starts (S <= SMax,
  // checked by the host), formed only then.
  if (Windows) begin : g_list
    always_comb begin
      bl_d = bl_q;
      bs_d = bs_q;
      if (mk_list) begin
        bl_d = '0;
        bs_d = '0;
        for (int i = 0; i < SMax && 32'(i) < bdiv; i++) begin  // a run-time bound: not unrolled
          if (wr_d.b0 + 32'(i) < 32'(n_p) && active_q[Pw'(wr_d.b0 + 32'(i))]) begin
            bl_d[bs_d[BIw-1:0]] = Pw'(wr_d.b0 + 32'(i));
            bs_d = bs_d + 16'd1;
          end
        end
      end
    end
  end else begin : g_no_list
    logic unused_list;
    assign unused_list = ^{mk_list, bl_q, bs_q};
    assign bl_d = '0;
    assign bs_d = '0;
  end

  // Encoder group.
  logic [ELanes-1:0] enc_valid;
  logic              enc_last;
  // Read only while encoding (every use is in StEnc).
  always_comb begin
    for (int e = 0; e < ELanes; e++) begin
      enc_valid[e] = st_q == StEnc && 32'(e) < 32'(elanes) && 32'(i0_q) + 32'(e) < 32'(n_in);
      enc_rate_o[e] = '0;
      enc_acc_o[e]  = '0;
      if (enc_valid[e] && 32'(i0_q) + 32'(e) < MaxIn) begin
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
  assign enc_t_o      = t_q + wk;
  assign enc_i0_o     = i0_q;

  // Layer step: the barrier, and the critical core (lowest-numbered core finishing last).
  logic        step_end;
  logic [5:0]  crit;
  logic [15:0] max_fired;
  logic [15:0] sum_wb, sum_sat, sum_fire;
  logic [15:0] sum_ld, sum_tbwb, sum_breg, sum_wrow, sum_add, sum_upd;
  always_comb begin
    step_end  = 1'b1;
    crit      = '0;
    max_fired = '0;
    sum_wb    = '0;
    sum_sat   = '0;
    sum_fire  = '0;
    {sum_ld, sum_tbwb, sum_breg, sum_wrow, sum_add, sum_upd} = '0;
    for (int c = NCores - 1; c >= 0; c--) begin
      if (core_busy_i[c] && !core_last_i[c]) step_end = 1'b0;
      if (core_last_i[c]) crit = 6'(c);
    end
    for (int c = 0; c < NCores; c++) begin
      if (core_fired_i[c] > max_fired) max_fired = core_fired_i[c];
      sum_wb   = sum_wb + core_n_wb_i[c];
      sum_sat  = sum_sat + core_n_sat_i[c];
      sum_fire = sum_fire + core_n_fire_i[c];
      if (Windows) begin
        sum_ld   = sum_ld + core_n_ld_i[c];
        sum_tbwb = sum_tbwb + core_n_tbwb_i[c];
        sum_breg = sum_breg + core_n_breg_i[c];
        sum_wrow = sum_wrow + core_n_wrow_i[c];
        sum_add  = sum_add + core_n_add_i[c];
        sum_upd  = sum_upd + core_n_upd_i[c];
      end
    end
  end

  // ETS: the observed neuron n of layer l lives in core n / n_c, chunk (n mod n_c) / lanes,
  // lane (n mod n_c) mod lanes (divisions by small runtime values, once at issue).
  logic [15:0] ets_n, ets_j;  // ets_j: n mod n_c, formed in the issue of an ETS (the sequencer)
  assign ets_n = 16'(instr[7:0]);

  logic [NEts-1:0]       ets_lane_ok;
  logic [NEts-1:0][15:0] ets_p;
  // Formed only in StEts, the one state that uses them (0 otherwise: no lane is stepped and the
  // vmem ports see no lane, ets_lane_o).
  always_comb begin
    for (int e = 0; e < NEts; e++) begin
      ets_lane_ok[e]  = 1'b0;
      ets_p[e]        = '0;
      ets_vaddr_o[e]  = '0;
      ets_delta_o[e]  = '0;
      ets_active_o[e] = 1'b0;
      if (st_q == StEts) begin
        ets_lane_ok[e] = 32'(e) < 32'(etslanes) && 32'(eg_q) + 32'(e) < 32'(n_rays);
        ets_p[e]       = 16'((32'(eg_q) + 32'(e)) * 32'(spr) + 32'(ek_q));
        ets_vaddr_o[e] = VAw'(core_vbase_o + 32'(ets_p[e]) * 32'(l_chunks) + 32'(ech_q));
        ets_delta_o[e] = delta_q[Pw'(ets_p[e])];
        ets_active_o[e] = ets_lane_ok[e] && active_q[Pw'(ets_p[e])];
      end
    end
  end

  // ---------------------------------------------------------------- the sequencer
  always_comb begin
    st_d     = st_q;
    pc_d     = pc_q;
    t_d      = t_q;
    tend_d   = tend_q;
    lay_d    = lay_q;
    p_d      = p_q;
    i0_d     = i0_q;
    eg_d     = eg_q;
    ek_d     = ek_q;
    ech_d    = ech_q;
    ec_d     = ec_q;
    el_d     = el_q;
    active_d = active_q;
    wr_d     = wr_q;
    tbf_d    = 1'b0;
    mk_list  = 1'b0;
    ets_j    = '0;
    clr      = 1'b0;
    tact_we  = 1'b0;
    enc_we   = 1'b0;
    for (int i = 0; i < CntNum; i++) cnt_inc[i] = '0;
    lspk_inc = '0;
    lac_inc  = '0;
    core_start_o   = 1'b0;
    sb_enc_we_o    = 1'b0;
    ets_step_o     = '0;

    if (st_q != StIdle && st_q != StDone) cnt_inc[CntCycles] = 64'd1;

    unique case (st_q)
      StIdle, StDone: begin
        if (start_i) begin
          st_d = StIssue;
          pc_d = '0;
        end
      end

      StIssue: begin
        cnt_inc[CntBusyCtrl] = 64'd1;
        pc_d = pc_q + 1'b1;
        unique case (op)
          OpHalt: st_d = StDone;
          OpClr: begin
            clr      = 1'b1;
            t_d      = 16'd1;
            tend_d   = 16'd0;
            active_d = '1;
            wr_d.win    = 16'd1;
            wr_d.inwin  = 1'b0;
            wr_d.tag    = wr_q.tag + 32'd1;
          end
          OpSett: begin
            t_d     = 16'(instr[25:13]);
            tend_d  = 16'(instr[12:0]);
            wr_d.win   = 16'd1;
            wr_d.inwin = 1'b0;
            wr_d.tag   = wr_q.tag + 32'd1;
          end
          OpWin: begin  // win = min(W, t_end - t + 1), 1 when t > t_end
            wr_d.win   = t_q <= tend_q && 16'(instr[25:13]) > tend_q - t_q ? tend_q - t_q + 16'd1
                    : t_q <= tend_q ? 16'(instr[25:13]) : 16'd1;
            wr_d.batch = 16'(instr[12:0]);
            wr_d.inwin = 1'b1;
          end
          OpLoop: begin
            t_d     = t_q + wwin;
            wr_d.win   = 16'd1;
            wr_d.inwin = 1'b0;
            wr_d.tag   = wr_q.tag + 32'd1;
            if (t_q + wwin <= tend_q) pc_d = Cw'(instr[15:0]);
          end
          OpEnc: begin
            if (first_act != (Pw + 1)'(MaxP)) begin
              st_d = StEnc;
              p_d  = Pw'(first_act);
              i0_d = '0;
              wr_d.k  = '0;
            end
          end
          OpLayer: begin
            lay_d = lay_sel;
            wr_d.tb  = wr_q.inwin && instr[8];
            if (first_act != (Pw + 1)'(MaxP)) begin
              st_d = StStep;
              p_d  = Pw'(first_act);
              wr_d.fa = first_act;
              wr_d.k  = '0;
              core_start_o = 1'b1;
              if (Windows && wr_q.inwin && instr[8]) begin  // the batch of the first active sample
                wr_d.b0    = (32'(first_act) / bdiv) * bdiv;
                mk_list = 1'b1;
                tbf_d   = 1'b1;
              end
            end
          end
          OpEts: begin
            lay_d = lay_sel;
            ec_d  = 6'(32'(ets_n) / 32'(l_nc));
            ets_j = ets_n - 16'((32'(ets_n) / 32'(l_nc)) * 32'(l_nc));
            ech_d = 16'(32'(ets_j) / 32'(lanes));
            el_d  = 6'(32'(ets_j) % 32'(lanes));
            eg_d  = '0;
            ek_d  = '0;
            if (n_rays != 16'd0 && spr != 16'd0) st_d = StEts;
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
          if (wk + 16'd1 < wwin) begin
            wr_d.k = wk + 16'd1;  // the sample's next step of the window
          end else if (next_act == (Pw + 1)'(MaxP)) begin
            st_d = StIssue;
          end else begin
            wr_d.k = '0;
            p_d = Pw'(next_act);
          end
        end
      end

      StStep: begin
        // Per-cycle sums of the cores' write-backs; the ACs once per spike (core 0, chunk 0).
        cnt_inc[CntVReads]  = 64'(sum_wb) + 64'(sum_ld);
        cnt_inc[CntVWrites] = 64'(sum_wb) + 64'(sum_tbwb);
        cnt_inc[CntBias]    = 64'(sum_wb) + 64'(sum_upd);
        cnt_inc[CntSat]     = 64'(sum_sat);
        cnt_inc[CntSpikes]  = 64'(sum_fire);
        lspk_inc = 64'(sum_fire);
        if (core_add0_i[0]) begin
          cnt_inc[CntAc]     = tb_on ? 64'(l_nout) * 64'(core_grp0_i) : 64'(l_nout);
          cnt_inc[CntWReads] = tb_on ? 64'd0 : 64'(l_nout);
          lac_inc = cnt_inc[CntAc];
        end
        if (tb_on) begin  // time_batched: a weight row once per (row, window, batch)
          cnt_inc[CntWReads]    = 64'(sum_wrow);
          cnt_inc[CntBiasReads] = 64'(sum_breg);
          cnt_inc[CntWregW]     = 64'(sum_wrow);
          cnt_inc[CntWregR]     = 64'(sum_add);
          cnt_inc[CntPsum]      = 64'(sum_add) + 64'(sum_upd);
          cnt_inc[CntVregR]     = 64'(sum_upd) * 64'd2;  // the membrane and the bias register
          cnt_inc[CntVregW]     = 64'(sum_upd);
        end
        if (step_end) begin
          cnt_inc[CntStWf]       = 64'(core_st_wf_i[crit]);
          cnt_inc[CntStBank]     = 64'(core_st_bank_i[crit]);
          cnt_inc[CntStFifo]     = 64'(core_st_fifo_i[crit]);
          cnt_inc[CntStDrain]    = 64'(core_st_drain_i[crit]);
          cnt_inc[CntBusyRouter] = 64'(max_fired);
          if (tb_on) begin
            if (next_act == (Pw + 1)'(MaxP)) begin
              st_d = StIssue;
            end else begin  // the next non-empty batch
              wr_d.b0    = (32'(next_act) / bdiv) * bdiv;
              mk_list = 1'b1;
              tbf_d   = 1'b1;
              core_start_o = 1'b1;
            end
          end else if (next_act != (Pw + 1)'(MaxP)) begin
            p_d = Pw'(next_act);
            core_start_o = 1'b1;
          end else if (wk + 16'd1 < wwin) begin  // the window's next slot, from the first sample
            wr_d.k = wk + 16'd1;
            p_d = Pw'(wr_q.fa);
            core_start_o = 1'b1;
          end else begin
            st_d = StIssue;
          end
        end
      end

      StEts: begin
        cnt_inc[CntBusyEts] = 64'd1;
        cnt_inc[CntStEts]   = 64'd1;
        for (int e = 0; e < NEts; e++) begin
          ets_step_o[e] = ets_lane_ok[e];
          if (ets_active_o[e]) begin
            if (ets_stop_i[e]) active_d[Pw'(ets_p[e])] = 1'b0;
            cnt_inc[CntEtsStop] = cnt_inc[CntEtsStop] + 64'(ets_stop_i[e]);
            cnt_inc[CntEtsCont] = cnt_inc[CntEtsCont] + 64'(!ets_stop_i[e]);
          end
        end
        ek_d = ek_q + 16'd1;
        if (ek_q + 16'd1 >= spr) begin
          ek_d = '0;
          eg_d = eg_q + 16'(etslanes);
          if (32'(eg_q) + 32'(etslanes) >= 32'(n_rays)) st_d = StIssue;
        end
      end

      default: st_d = StIdle;
    endcase
  end

  // ---------------------------------------------------------------- registers
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      st_q     <= StIdle;
      pc_q     <= '0;
      t_q      <= '0;
      tend_q   <= '0;
      lay_q    <= '0;
      p_q      <= '0;
      i0_q     <= '0;
      eg_q     <= '0;
      ek_q     <= '0;
      ech_q    <= '0;
      ec_q     <= '0;
      el_q     <= '0;
      active_q <= '0;
      // Field by field (Icarus rejects a struct assignment pattern here, docs/verification.md).
      wr_q.win   <= 16'd1;
      wr_q.batch <= 16'd1;
      wr_q.inwin <= 1'b0;
      wr_q.k     <= '0;
      wr_q.tb    <= 1'b0;
      wr_q.tag   <= 32'd1;
      wr_q.fa    <= '0;
      wr_q.b0    <= '0;
      tbf_q    <= 1'b0;
      bl_q     <= '0;
      bs_q     <= '0;
    end else begin
      st_q     <= st_d;
      pc_q     <= pc_d;
      t_q      <= t_d;
      tend_q   <= tend_d;
      lay_q    <= lay_d;
      p_q      <= p_d;
      i0_q     <= i0_d;
      eg_q     <= eg_d;
      ek_q     <= ek_d;
      ech_q    <= ech_d;
      ec_q     <= ec_d;
      el_q     <= el_d;
      active_q <= active_d;
      wr_q     <= wr_d;
      tbf_q    <= tbf_d;
      bl_q     <= bl_d;
      bs_q     <= bs_d;
    end
  end

  // Per-sample arrays: words plus flash-cleared valid bits (CLR), invalid words read as 0.
  always_ff @(posedge clk_i) begin
    if (tact_we) tact_q[p_q] <= t_q + wk;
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
      cnt_q   <= '0;
      lspk_q  <= '0;
      lac_q   <= '0;
      cbusy_q <= '0;
    end else if (start_i && (st_q == StIdle || st_q == StDone)) begin
      cnt_q   <= '0;
      lspk_q  <= '0;
      lac_q   <= '0;
      cbusy_q <= '0;
    end else begin
      for (int i = 0; i < CntNum; i++) cnt_q[i] <= cnt_q[i] + cnt_inc[i];
      lspk_q[lay_q] <= lspk_q[lay_q] + lspk_inc;
      lac_q[lay_q]  <= lac_q[lay_q] + lac_inc;
      for (int c = 0; c < NCores; c++) cbusy_q[c] <= cbusy_q[c] + 64'(core_busy_i[c]);
    end
  end

  // ---------------------------------------------------------------- outputs
  assign busy_o = st_q != StIdle && st_q != StDone;
  assign done_o = st_q == StDone;

  assign sb_tag_o       = wr_q.tag;
  assign sb_p_o         = p_q;
  assign sb_k_o         = Kw'(wk);
  assign sb_enc_valid_o = enc_valid;
  assign sb_lay_o       = lay_q;
  assign sb_union_o     = Windows && tbf_q;
  assign core_clr_o     = clr;
  // The loop order as the cores see it when a step starts (the issue cycle decides it).
  assign tb_o  = Windows && ((st_q == StIssue) ? (op == OpLayer && wr_q.inwin && instr[8]) : wr_q.tb);
  assign win_o = wwin;
  assign bs_o  = bs_q;
  assign bl_o  = bl_q;

  assign ets_ray_start_o = ek_q == 16'd0;
  assign ets_tau_o       = tau;
  assign ets_core_o      = ec_q;
  assign ets_lane_o      = st_q == StEts ? el_q : 6'h3f;  // no lane: the vmem ports idle
  assign host_vaddr_o    = VAw'(host_raddr_i[19:0]);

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
      RdCoreBusy: host_rdata_o = (host_raddr_i < NCores) ? cbusy_q[host_raddr_i[5:0]] : '0;
      default: ;
    endcase
  end

endmodule
