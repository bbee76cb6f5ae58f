// snpu_top: the spiking NeRF processing unit (docs/architecture.md, "The SNPU machine").
// NCores neuron cores with NLanes AC lanes and a spike FIFO each, the spike router, one
// ELanes-wide input encoder, NEts ETS lanes, the spike buffer, the controller and the output
// unit. The host loads code, descriptors, weights, biases, constants and the packet through
// the write port, pulses start_i, waits for done_o and reads results through the read port.
// The parameters are maxima (rtl/snpu_config.svh, generated from the architecture spec); the
// configuration registers select the spec that is simulated (rtl/tb/rtl_backend.cpp).
module snpu_top #(
  parameter int NCores  = 4,
  parameter int NLanes  = 16,
  parameter int ELanes  = 16,
  parameter int NEts    = 4,
  parameter int MaxD    = 64,
  parameter int MaxLinks = 16,
  parameter int MaxP    = 256,
  parameter int MaxL    = 8,
  parameter int MaxIn   = 128,
  parameter int MaxN    = 256,
  parameter int MaxCode = 256,
  parameter int WDepth  = 16384,
  parameter int BDepth  = 256,
  parameter int VDepth  = 16384,
  parameter int WMax    = 8,   // spike-buffer window slots: the largest window
  parameter int SMax    = 8,   // samples of a time_batched batch (membrane file, sample list)
  parameter int BMax    = 32,  // entries of the lane psum file: W · S <= BMax
  parameter int PuMax   = 1,   // neuron-update units per lane (time_batch.update_units)
  // 1: windows and the time_batched loop order (the windowed model); 0: the event model, built
  // without them (WMax = SMax = BMax = 1) for programs without WIN (rtl/CMakeLists.txt).
  parameter bit Windows = 1'b1
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  input  logic        host_we_i,
  input  logic [3:0]  host_sel_i,
  input  logic [31:0] host_addr_i,
  input  logic [63:0] host_data_i,
  input  logic [3:0]  host_rsel_i,
  input  logic [31:0] host_raddr_i,
  output logic [63:0] host_rdata_o,
  input  logic        start_i,
  output logic        busy_o,
  output logic        done_o
);

  import snpu_pkg::*;

  localparam int Sw  = (MaxIn > MaxN) ? MaxIn : MaxN;
  localparam int Pw  = $clog2(MaxP);
  localparam int Lw  = $clog2(MaxL);
  localparam int VAw = $clog2(VDepth);
  localparam int Kw  = WMax > 1 ? $clog2(WMax) : 1;

  // Encoder.
  logic                     enc_coding;
  logic [31:0]              enc_seed, enc_sid;
  logic [15:0]              enc_t, enc_i0;
  logic [ELanes-1:0][31:0]  enc_rate, enc_acc_rd, enc_acc_wr;
  logic [ELanes-1:0]        enc_fire, enc_neg;
  // Spike buffer.
  logic                     sb_enc_we, sb_union;
  logic [31:0]              sb_tag;
  logic [Pw-1:0]            sb_p;
  logic [Kw-1:0]            sb_k;
  logic [ELanes-1:0]        sb_enc_valid;
  logic [Lw-1:0]            sb_lay;
  // Windows.
  logic                     tb;
  logic [15:0]              win, bs;
  logic [SMax-1:0][Pw-1:0]  bl;
  logic [NCores-1:0]        q_en;
  logic [NCores-1:0][1:0]   q_seg;
  logic [NCores-1:0][15:0]  q_idx;
  logic [NCores-1:0][BMax-1:0] q_mask, q_neg;
  logic [3:0]               sb_src_kind;
  logic [3:0][Lw-1:0]       sb_src_layer;
  logic [Sw-1:0]            vec0, vec1, vec2, vec3, neg0, neg1, neg2, neg3;
  // ETS.
  logic [NEts-1:0]          ets_step, ets_active, ets_stop;
  logic                     ets_ray_start;
  logic [NEts-1:0][15:0]    ets_delta;
  logic [63:0]              ets_tau;
  logic [5:0]               ets_core, ets_lane;
  logic [NEts-1:0][VAw-1:0] ets_vaddr;
  logic [VAw-1:0]           host_vaddr;
  // Cores.
  logic                     core_clr, core_start, core_is_out, core_sgn;
  logic [NCores-1:0][15:0]  core_base, core_m;
  logic [6:0]               core_lanes;
  logic [15:0]              core_chunks0, core_p, core_depth, core_par, core_upd;
  logic [31:0]              core_wbase, core_bbase, core_vbase;
  logic [5:0]               core_vmem_bits, core_thr_exp;
  logic [5:0]               core_wbits;
  logic [15:0]              core_wbeat_bits;
  logic [1:0]               core_vports, rt_topo;
  logic [3:0]               rt_hop_regs;
  logic [6:0]               rt_cores;
  logic [NCores-1:0]        link_busy;
  logic [2:0]               core_n_src;
  logic [3:0][15:0]         core_src_begin, core_src_n, core_src_row;
  logic [NCores-1:0]        core_busy, core_last, core_add0, core_pop, core_scan;
  logic [NCores-1:0][15:0]  core_grp;  // the ACs count core 0's (every core adds the same spikes)
  if (NCores > 1) begin : g_grp_unused
    logic unused_grp;
    assign unused_grp = ^core_grp[NCores-1:1];
  end
  logic [NCores-1:0][15:0]  core_n_wb, core_n_sat, core_n_fire, core_st_wf, core_st_bank;
  logic [NCores-1:0][15:0]  core_n_ld, core_n_tbwb, core_n_breg, core_n_wrow, core_n_add, core_n_upd;
  logic [NCores-1:0][15:0]  core_st_fifo, core_st_drain, core_fired, core_head;
  logic [NCores-1:0]        core_head_neg;  // the FIFO heads' signs (-1 spikes of signed layers)
  logic [NCores*NEts*48-1:0] core_ets_state;   // core c, port e (the lane ets_lane)
  logic [NCores*48-1:0]      core_host_state;  // core c (the lane of host_raddr_i)
  // Router.
  logic [NCores-1:0]        dlv_valid;
  logic [NCores-1:0][15:0]  dlv_idx;
  logic [NCores-1:0]        dlv_neg;
  logic [63:0]              ctrl_rdata;

  snpu_ctrl #(
    .NCores (NCores), .ELanes (ELanes), .NEts (NEts), .MaxP (MaxP), .MaxL (MaxL),
    .MaxIn (MaxIn), .MaxCode (MaxCode), .VDepth (VDepth), .WMax (WMax), .SMax (SMax),
    .Windows (Windows)
  ) u_ctrl (
    .clk_i            (clk_i),
    .rst_ni           (rst_ni),
    .host_we_i        (host_we_i),
    .host_sel_i       (host_sel_i),
    .host_addr_i      (host_addr_i),
    .host_data_i      (host_data_i),
    .host_rsel_i      (host_rsel_i),
    .host_raddr_i     (host_raddr_i),
    .host_rdata_o     (ctrl_rdata),
    .start_i          (start_i),
    .busy_o           (busy_o),
    .done_o           (done_o),
    .enc_coding_o     (enc_coding),
    .enc_seed_o       (enc_seed),
    .enc_sid_o        (enc_sid),
    .enc_t_o          (enc_t),
    .enc_i0_o         (enc_i0),
    .enc_rate_o       (enc_rate),
    .enc_acc_o        (enc_acc_rd),
    .enc_fire_i       (enc_fire),
    .enc_acc_i        (enc_acc_wr),
    .sb_tag_o         (sb_tag),
    .sb_p_o           (sb_p),
    .sb_k_o           (sb_k),
    .sb_enc_we_o      (sb_enc_we),
    .sb_enc_valid_o   (sb_enc_valid),
    .sb_lay_o         (sb_lay),
    .sb_union_o       (sb_union),
    .tb_o             (tb),
    .win_o            (win),
    .bs_o             (bs),
    .bl_o             (bl),
    .sb_src_kind_o    (sb_src_kind),
    .sb_src_layer_o   (sb_src_layer),
    .core_clr_o       (core_clr),
    .core_start_o     (core_start),
    .core_base_o      (core_base),
    .core_m_o         (core_m),
    .core_lanes_o     (core_lanes),
    .core_chunks0_o   (core_chunks0),
    .core_wbase_o     (core_wbase),
    .core_bbase_o     (core_bbase),
    .core_vbase_o     (core_vbase),
    .core_p_o         (core_p),
    .core_is_out_o    (core_is_out),
    .core_sgn_o       (core_sgn),
    .core_vmem_bits_o (core_vmem_bits),
    .core_thr_exp_o   (core_thr_exp),
    .core_wbits_o     (core_wbits),
    .core_wbeat_bits_o (core_wbeat_bits),
    .core_vports_o    (core_vports),
    .rt_topo_o        (rt_topo),
    .rt_hop_regs_o    (rt_hop_regs),
    .rt_cores_o       (rt_cores),
    .core_depth_o     (core_depth),
    .core_par_o       (core_par),
    .core_upd_o       (core_upd),
    .core_n_src_o     (core_n_src),
    .core_src_begin_o (core_src_begin),
    .core_src_n_o     (core_src_n),
    .core_src_row_o   (core_src_row),
    .core_busy_i      (core_busy),
    .core_last_i      (core_last),
    .core_add0_i      (core_add0),
    .core_grp0_i      (core_grp[0]),
    .core_n_wb_i      (core_n_wb),
    .core_n_ld_i      (core_n_ld),
    .core_n_tbwb_i    (core_n_tbwb),
    .core_n_breg_i    (core_n_breg),
    .core_n_wrow_i    (core_n_wrow),
    .core_n_add_i     (core_n_add),
    .core_n_upd_i     (core_n_upd),
    .core_n_sat_i     (core_n_sat),
    .core_n_fire_i    (core_n_fire),
    .core_st_wf_i     (core_st_wf),
    .core_st_bank_i   (core_st_bank),
    .core_st_fifo_i   (core_st_fifo),
    .core_st_drain_i  (core_st_drain),
    .core_fired_i     (core_fired),
    .ets_step_o       (ets_step),
    .ets_ray_start_o  (ets_ray_start),
    .ets_active_o     (ets_active),
    .ets_delta_o      (ets_delta),
    .ets_tau_o        (ets_tau),
    .ets_core_o       (ets_core),
    .ets_lane_o       (ets_lane),
    .ets_vaddr_o      (ets_vaddr),
    .ets_stop_i       (ets_stop),
    .host_vaddr_o     (host_vaddr)
  );

  snpu_encoder #(.ELanes (ELanes)) u_encoder (
    .coding_i    (enc_coding),
    .seed_i      (enc_seed),
    .sample_id_i (enc_sid),
    .t_i         (enc_t),
    .i0_i        (enc_i0),
    .rate_i      (enc_rate),
    .enc_i       (enc_acc_rd),
    .fire_o      (enc_fire),
    .neg_o       (enc_neg),
    .enc_o       (enc_acc_wr)
  );

  snpu_spike_buf #(
    .MaxP (MaxP), .MaxL (MaxL), .MaxIn (MaxIn), .MaxN (MaxN), .ELanes (ELanes),
    .NCores (NCores), .WMax (WMax), .SMax (SMax), .BMax (BMax), .Windows (Windows)
  ) u_spike_buf (
    .clk_i        (clk_i),
    .rst_ni       (rst_ni),
    .tag_i        (sb_tag),
    .p_i          (sb_p),
    .k_i          (sb_k),
    .enc_we_i     (sb_enc_we),
    .enc_i0_i     (enc_i0),
    .enc_valid_i  (sb_enc_valid),
    .enc_fire_i   (enc_fire),
    .enc_neg_i    (enc_neg),
    .step_i       (core_start),
    .lay_i        (sb_lay),
    .dlv_valid_i  (dlv_valid),
    .dlv_idx_i    (dlv_idx),
    .dlv_neg_i    (dlv_neg),
    .tb_i         (tb),
    .win_i        (win),
    .bs_i         (bs),
    .bl_i         (bl),
    .union_i      (sb_union),
    .q_en_i       (q_en),
    .q_seg_i      (q_seg),
    .q_idx_i      (q_idx),
    .q_mask_o     (q_mask),
    .q_neg_o      (q_neg),
    .rd_en_i      (core_scan != '0),
    .src_kind_i   (sb_src_kind),
    .src_layer_i  (sb_src_layer),
    .vec0_o       (vec0),
    .vec1_o       (vec1),
    .vec2_o       (vec2),
    .vec3_o       (vec3),
    .neg0_o       (neg0),
    .neg1_o       (neg1),
    .neg2_o       (neg2),
    .neg3_o       (neg3)
  );

  snpu_router #(.NCores (NCores), .MaxLinks (MaxLinks)) u_router (
    .clk_i       (clk_i),
    .rst_ni      (rst_ni),
    .start_i     (start_i),
    .topo_i      (rt_topo),
    .hop_regs_i  (rt_hop_regs),
    .cores_i     (rt_cores),
    .busy_o      (link_busy),
    .in_valid_i  (core_pop),
    .in_idx_i    (core_head),
    .in_neg_i    (core_head_neg),
    .out_valid_o (dlv_valid),
    .out_idx_o   (dlv_idx),
    .out_neg_o   (dlv_neg)
  );

  for (genvar e = 0; e < NEts; e++) begin : g_ets
    logic signed [47:0] acc;
    logic [63:0]        logt;
    assign acc = (32'(ets_core) < NCores && 32'(ets_lane) < NLanes) ?
                 core_ets_state[(32'(ets_core) * NEts + e) * 48 +: 48]
                 : '0;
    snpu_ets u_ets (
      .clk_i       (clk_i),
      .rst_ni      (rst_ni),
      .step_i      (ets_step[e]),
      .ray_start_i (ets_ray_start),
      .active_i    (ets_active[e]),
      .acc_i       (acc),
      .delta_i     (ets_delta[e]),
      .tau_i       (ets_tau),
      .stop_o      (ets_stop[e]),
      .logt_o      (logt)
    );
  end

  for (genvar c = 0; c < NCores; c++) begin : g_core
    logic host_core;
    assign host_core = host_we_i && host_addr_i[31:26] == 6'(c) &&
                       (host_sel_i == SpWeight || host_sel_i == SpBias || host_sel_i == SpState);
    snpu_core #(
      .NLanes (NLanes), .MaxD (MaxD), .Sw (Sw), .NEts (NEts), .WDepth (WDepth),
      .BDepth (BDepth), .VDepth (VDepth), .MaxP (MaxP), .MaxN (MaxN), .WMax (WMax), .SMax (SMax),
      .BMax (BMax), .PuMax (PuMax), .Windows (Windows)
    ) u_core (
      .clk_i             (clk_i),
      .rst_ni            (rst_ni),
      .clr_i             (core_clr),
      .start_i           (core_start),
      .base_i            (core_base[c]),
      .m_i               (core_m[c]),
      .lanes_i           (core_lanes),
      .chunks0_i         (core_chunks0),
      .wbase_i           (core_wbase),
      .bbase_i           (core_bbase),
      .vbase_i           (core_vbase),
      .p_i               (core_p),
      .is_out_i          (core_is_out),
      .sgn_i             (core_sgn),
      .vmem_bits_i       (core_vmem_bits),
      .thr_exp_i         (core_thr_exp),
      .wbits_i           (core_wbits),
      .wbeat_bits_i      (core_wbeat_bits),
      .vports_i          (core_vports),
      .link_busy_i       (link_busy[c]),
      .depth_i           (core_depth),
      .tb_i              (tb),
      .win_i             (win),
      .bs_i              (bs),
      .bl_i              (bl),
      .par_i             (core_par),
      .upd_i             (core_upd),
      .q_en_o            (q_en[c]),
      .q_seg_o           (q_seg[c]),
      .q_idx_o           (q_idx[c]),
      .q_mask_i          (q_mask[c]),
      .q_neg_i           (q_neg[c]),
      .n_src_i           (core_n_src),
      .src_begin_i       (core_src_begin),
      .src_n_i           (core_src_n),
      .src_row_i         (core_src_row),
      .vec0_i            (vec0),
      .vec1_i            (vec1),
      .vec2_i            (vec2),
      .vec3_i            (vec3),
      .neg0_i            (neg0),
      .neg1_i            (neg1),
      .neg2_i            (neg2),
      .neg3_i            (neg3),
      .scan_o            (core_scan[c]),
      .busy_o            (core_busy[c]),
      .last_o            (core_last[c]),
      .first_chunk_add_o (core_add0[c]),
      .n_grp_o           (core_grp[c]),
      .n_wb_o            (core_n_wb[c]),
      .n_sat_o           (core_n_sat[c]),
      .n_fire_o          (core_n_fire[c]),
      .n_ld_o            (core_n_ld[c]),
      .n_tbwb_o          (core_n_tbwb[c]),
      .n_breg_o          (core_n_breg[c]),
      .n_wrow_o          (core_n_wrow[c]),
      .n_add_o           (core_n_add[c]),
      .n_upd_o           (core_n_upd[c]),
      .st_wf_o           (core_st_wf[c]),
      .st_bank_o         (core_st_bank[c]),
      .st_fifo_o         (core_st_fifo[c]),
      .st_drain_o        (core_st_drain[c]),
      .fired_o           (core_fired[c]),
      .pop_o             (core_pop[c]),
      .head_o            (core_head[c]),
      .head_neg_o        (core_head_neg[c]),
      .ets_vaddr_i       (ets_vaddr),
      .ets_lane_i        (ets_lane),
      .ets_state_o       (core_ets_state[c*NEts*48 +: NEts*48]),
      .host_vaddr_i      (host_vaddr),
      .host_rlane_i      (host_rsel_i == RdState ? host_raddr_i[25:20] : 6'h3f),
      .host_state_o      (core_host_state[c*48 +: 48]),
      .host_we_i         (host_core),
      .host_sel_i        (2'(host_sel_i - SpWeight)),
      .host_lane_i       (host_addr_i[25:20]),
      .host_addr_i       (host_addr_i[19:0]),
      .host_data_i       (host_data_i[47:0])
    );
  end

  snpu_out #(.NCores (NCores), .NLanes (NLanes)) u_out (
    .host_rsel_i  (host_rsel_i),
    .host_raddr_i (host_raddr_i),
    .ctrl_rdata_i (ctrl_rdata),
    .state_i      (core_host_state),
    .host_rdata_o (host_rdata_o)
  );

endmodule
