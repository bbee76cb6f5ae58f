// One neuron core (docs/architecture.md, "The SNPU machine" and "Cycle model contract"):
// NLanes AC lanes, the core's weight, bias and vmem macros (snpu_sram: one row holds a word
// per lane; the vmem holds v of IF layers, {count, v} of signed IF layers and acc of OUT
// layers, 48 bit), the core's spike
// FIFO, its event scanner and its sequencer. For one sample's layer step the core owns
// neurons [base, base+m) of the layer and runs chunks of NLanes consecutive neurons:
//   CsChunk (bias read, psum clear, the first spike's first weight beat) -> CsSpk (one beat of
//   the banked weight macro per cycle: one word of every bank; a row of lanes * weight_bits
//   bits is done when its bits are read, and its add lands in the next cycle, under the next
//   row's first beat) -> CsWb (the vmem read-modify-write: one cycle with two ports, a read
//   and a write cycle with one; spikes to the FIFO when they fit) -> CsStall (fifo_full) ...
//   -> CsDrain (until the FIFO is empty) -> CsHop (until none of the core's spikes is still
//   on the router's links after this cycle).
// A time_batched step (one batch of S samples over a window of W steps, docs/architecture.md
// "Dataflows") runs a second sequencer over the same macros, per chunk:
//   TbBias (bias read, psum file clear) -> TbLoad (S cycles: one vmem row into the membrane
//   file per cycle; the last one scans the window's union for the first spiking row and
//   issues its first beat) -> TbRow (the row's beats, then one add cycle per (sample, group of
//   P' steps) that spiked on it, P' adders into the group's psum entries; the last add scans
//   for the next row and issues its first beat) -> TbUpd (W * ceil(S / Pu) cycles, step-major:
//   Pu update units on Pu samples of one step, membrane + bias + psum, one saturation, the
//   compare, their spikes to the FIFO when they fit, else TbStall)
//   -> TbWb (S cycles: the membrane file back to the vmem) -> the next chunk, or CsDrain/CsHop.
module snpu_core #(
  parameter int NLanes  = 4,
  parameter int MaxD    = 32,
  parameter int Sw      = 64,
  parameter int NEts    = 1,
  parameter int WDepth  = 1024,
  parameter int BDepth  = 64,
  parameter int VDepth  = 1024,
  parameter int MaxP    = 64,
  parameter int MaxN    = 64,
  parameter int WMax    = 8,     // window slots
  parameter int SMax    = 8,     // samples of a batch: the membrane file's entries
  parameter int BMax    = 32,    // the psum file's entries: W · S <= BMax
  parameter int PuMax   = 1,     // neuron-update units per lane (time_batch.update_units <= PuMax)
  parameter bit Windows = 1'b1,  // 0: the event model, without the time_batched sequencer and files
  localparam int Pw  = $clog2(MaxP),
  localparam int Nw  = $clog2(MaxN),
  localparam int Kw  = WMax > 1 ? $clog2(WMax) : 1,
  localparam int Bw  = BMax > 1 ? $clog2(BMax) : 1,
  localparam int BIw = SMax > 1 ? $clog2(SMax) : 1,  // a sample of the batch
  localparam int WAw = $clog2(WDepth),
  localparam int BAw = $clog2(BDepth),
  localparam int VAw = $clog2(VDepth)
) (
  input  logic                      clk_i,
  input  logic                      rst_ni,
  input  logic                      clr_i,          // CLR: flash-clear the vmem banks
  // Layer step, from the controller (held for the whole step).
  input  logic                      start_i,        // begin a layer step next cycle (only
                                                    // when idle or in the last cycle)
  input  logic [15:0]               base_i,         // first neuron of this core: c * n_c
  input  logic [15:0]               m_i,            // neurons owned (0: nothing to do)
  input  logic [6:0]                lanes_i,        // lanes used (<= NLanes)
  input  logic [15:0]               chunks0_i,      // row stride of the per-lane layout
  input  logic [31:0]               wbase_i,
  input  logic [31:0]               bbase_i,
  input  logic [31:0]               vbase_i,        // + p * chunks0 + k
  input  logic [15:0]               p_i,
  input  logic                      is_out_i,
  input  logic                      sgn_i,          // signed IF layer: {c, v} words, -1 spikes
  input  logic [5:0]                vmem_bits_i,
  input  logic [5:0]                thr_exp_i,
  input  logic [5:0]                wbits_i,        // straps: weight width in the macro,
  input  logic [15:0]               wbeat_bits_i,   // bits one beat reads (width x banks),
  input  logic [1:0]                vports_i,       // vmem ports
  input  logic                      link_busy_i,    // the router: a spike of this core is
                                                    // still on a link after this cycle
  input  logic [15:0]               depth_i,
  // time_batched (held for the step): the window's steps, the batch's samples.
  input  logic                      tb_i,
  input  logic [15:0]               win_i,
  input  logic [15:0]               bs_i,
  input  logic [SMax-1:0][Pw-1:0]   bl_i,
  input  logic [15:0]               par_i,          // time_batch.parallel_steps P (>= 1)
  input  logic [15:0]               upd_i,          // time_batch.update_units Pu (1..PuMax)
  // The (step, sample) bits of the row being loaded (the spike buffer, one cycle after the
  // scan found it) and their signs.
  output logic                      q_en_o,
  output logic [1:0]                q_seg_o,
  output logic [15:0]               q_idx_o,
  input  logic [BMax-1:0]           q_mask_i,
  input  logic [BMax-1:0]           q_neg_i,
  // Source segments and vectors of the sample (from the spike buffer).
  input  logic [2:0]                n_src_i,
  input  logic [3:0][15:0]          src_begin_i,
  input  logic [3:0][15:0]          src_n_i,
  input  logic [3:0][15:0]          src_row_i,
  input  logic [Sw-1:0]             vec0_i,
  input  logic [Sw-1:0]             vec1_i,
  input  logic [Sw-1:0]             vec2_i,
  input  logic [Sw-1:0]             vec3_i,
  input  logic [Sw-1:0]             neg0_i,
  input  logic [Sw-1:0]             neg1_i,
  input  logic [Sw-1:0]             neg2_i,
  input  logic [Sw-1:0]             neg3_i,
  // Status of the step.
  output logic                      scan_o,         // reads vec*/neg* this cycle
  output logic                      busy_o,
  output logic                      last_o,         // the step's last busy cycle
  output logic                      first_chunk_add_o,  // a spike's adds, in chunk 0
  output logic [15:0]               n_grp_o,        // time_batched: the spikes this add cycle adds
  output logic [15:0]               n_wb_o,         // neurons written back this cycle
  output logic [15:0]               n_sat_o,
  output logic [15:0]               n_fire_o,
  output logic [15:0]               n_ld_o,         // time_batched, lanes of this cycle's:
  output logic [15:0]               n_tbwb_o,       //   membrane load, write-back,
  output logic [15:0]               n_breg_o,       //   bias read, weight-row load,
  output logic [15:0]               n_wrow_o,       //   add, neuron update
  output logic [15:0]               n_add_o,
  output logic [15:0]               n_upd_o,
  output logic [15:0]               st_wf_o,        // this step's stalls, incl. this cycle
  output logic [15:0]               st_bank_o,
  output logic [15:0]               st_fifo_o,
  output logic [15:0]               st_drain_o,
  output logic [15:0]               fired_o,        // F_c of this step, incl. this cycle
  // Router side of the FIFO.
  output logic                      pop_o,
  output logic [15:0]               head_o,
  output logic                      head_neg_o,     // the head spike is -1
  // ETS and host read ports of the vmem banks.
  input  logic [NEts-1:0][VAw-1:0]  ets_vaddr_i,
  input  logic [5:0]                ets_lane_i,     // the lane of the observed neuron
  output logic [NEts*48-1:0]        ets_state_o,    // ETS port e at e*48
  input  logic [VAw-1:0]            host_vaddr_i,
  input  logic [5:0]                host_rlane_i,
  output logic [47:0]               host_state_o,
  // Host DMA write port.
  input  logic                      host_we_i,
  input  logic [1:0]                host_sel_i,     // 0 weight, 1 bias, 2 vmem
  input  logic [5:0]                host_lane_i,
  input  logic [19:0]               host_addr_i,
  input  logic [47:0]               host_data_i
);

  typedef enum logic [3:0] {
    CsIdle, CsChunk, CsSpk, CsWb, CsStall, CsDrain, CsHop,
    TbBias, TbLoad, TbRow, TbUpd, TbStall, TbWb
  } cstate_e;

  cstate_e     st_d, st_q;
  logic [15:0] k_d, k_q;
  logic [7:0]  beat_d, beat_q;
  logic [1:0]  seg_d, seg_q;
  logic [15:0] pos_d, pos_q;
  logic [15:0] row_d, row_q;
  logic        neg_d, neg_q;
  logic [15:0] hi_d, hi_q;              // bits of the current weight row read (0: new row)
  logic        add_d, add_q;            // the row read last cycle is added this cycle
  logic        nega_d, nega_q;          // and its sign
  logic [PuMax*NLanes-1:0] held_d, held_q;  // fire bits of the chunk waiting for FIFO space
  logic [PuMax*NLanes-1:0] hneg_d, hneg_q;  // and their signs
  logic [15:0] hk_d, hk_q;              // and its chunk
  logic [15:0] swf_d, swf_q, sbank_d, sbank_q, sfifo_d, sfifo_q, sdrain_d, sdrain_q;
  logic [15:0] fired_d, fired_q;
  // time_batched: the load/write-back sample, the update's (step, sample), the row's pending
  // (step, sample) adds and their signs, whether the row's bits arrive this cycle.
  typedef struct packed {
    logic [15:0]     s, uk, us, qi;   // qi: the row's source index, for the query
    logic [BMax-1:0] pend, pneg;
  } tbr_t;
  tbr_t        tr_d, tr_q;
  logic        fresh_d, fresh_q;
  cstate_e     st_n;
  logic [15:0] k_n, swf_n, sbank_n, sfifo_n, sdrain_n, fired_n;

  // Scanner.
  logic        sc_found, sc_neg;
  logic [1:0]  sc_seg, sc_cur_seg;
  logic [15:0] sc_idx, sc_cur_pos;

  logic tb;    // this step runs time_batched (never in the event model)
  assign tb = Windows && tb_i;
  logic scan;  // the scanner's result is used this cycle (the spike buffer reads for it)
  logic tb_scan;  // time_batched: the next spiking row of the window's union is searched
  assign scan   = st_q == CsChunk || (st_q == CsSpk && hi_q == 16'd0) || tb_scan;
  assign scan_o = scan;

  snpu_spike_scan #(.Sw (Sw)) u_scan (
    .en_i        (scan),
    .n_src_i     (n_src_i),
    .begin_i     (src_begin_i),
    .n_i         (src_n_i),
    .vec0_i      (vec0_i),
    .vec1_i      (vec1_i),
    .vec2_i      (vec2_i),
    .vec3_i      (vec3_i),
    .neg0_i      (neg0_i),
    .neg1_i      (neg1_i),
    .neg2_i      (neg2_i),
    .neg3_i      (neg3_i),
    .cur_seg_i   (sc_cur_seg),
    .cur_pos_i   (sc_cur_pos),
    .found_o     (sc_found),
    .found_seg_o (sc_seg),
    .found_idx_o (sc_idx),
    .found_neg_o (sc_neg)
  );

  // Datapath control.
  logic              chunk_clear, add, wb;
  logic [15:0]       kd;                // chunk whose fire bits go to the FIFO
  logic [NLanes-1:0] valid, fire, fneg, sat;  // update unit 0 (the event order's neuron)
  logic [PuMax*NLanes-1:0] fire_all, neg_all, sat_all;  // every update unit's
  logic [PuMax*NLanes-1:0]       push_fire, push_neg;  // update unit i's lanes at i * NLanes
  logic [PuMax*NLanes-1:0][15:0] push_idx;
  logic              push, fits, fpop;
  logic [15:0]       fcount;
  logic              last_chunk;
  logic [WAw-1:0]    waddr;
  logic [BAw-1:0]    baddr;
  logic [VAw-1:0]    vaddr;
  logic              rd;                // a weight beat this cycle
  logic [15:0]       rd_row;            // of this row
  logic [15:0]       hi_n;              // bits of the row read after it
  logic [15:0]       wrow_bits;
  logic [NLanes-1:0] rmask;             // lanes whose weight is complete after the beat
  logic              vrd;               // one vmem port: the read cycle of the write-back
  logic              wb_cycle;          // CsWb's write cycle
  logic              tb_clr, tb_ld, tb_add, tb_upd, tb_wb;  // time_batched datapath
  logic [Bw-1:0]     tb_u;              // psum entry of the add
  logic [BMax-1:0]   tb_grp;            // the entries of this add: one (sample, group)
  logic [BMax-1:0]   cur_pend, cur_neg;
  logic [15:0]       upd_u;             // psum entry of update unit 0: k * S + s
  logic [PuMax-1:0]  uact;              // update units working this cycle (samples s + i < S)
  logic [Pw-1:0]     tb_p;              // the sample of the load / write-back
  logic              drain_more;        // spikes left in the FIFO after this cycle's push

  assign waddr = WAw'(wbase_i + 32'(rd_row) * 32'(chunks0_i) + 32'(k_q));
  assign wrow_bits = 16'(32'(lanes_i) * 32'(wbits_i));
  assign hi_n = 16'(32'(hi_q) + 32'(wbeat_bits_i));
  assign wb_cycle = st_q == CsWb && (vports_i >= 2'd2 || beat_q != 8'd0);

  // Lane n's weight occupies bits [n*wbits, (n+1)*wbits) of the row: it is in the macro's
  // output register once a beat has read past its last bit.
  always_comb begin
    logic [31:0] e;
    e = '0;
    rmask = '0;
    if (rd) begin
      for (int n = 0; n < NLanes; n++) begin
        e = e + 32'(wbits_i);
        rmask[n] = e <= 32'(hi_n);
      end
    end
  end
  assign baddr = BAw'(bbase_i + 32'(k_q));
  assign tb_p  = bl_i[tr_q.s[BIw-1:0]];
  assign vaddr = VAw'(vbase_i + (tb ? 32'(tb_p) : 32'(p_i)) * 32'(chunks0_i) + 32'(k_q));
  assign upd_u = 16'(32'(tr_q.uk) * 32'(bs_i) + 32'(tr_q.us));
  logic [15:0] n_uact;  // how many
  always_comb begin
    n_uact = '0;
    for (int i = 0; i < PuMax; i++) begin
      uact[i] = tb_upd && 32'(i) < 32'(upd_i) && 32'(tr_q.us) + 32'(i) < 32'(bs_i);
      n_uact  = n_uact + 16'(uact[i]);
    end
  end
  assign drain_more = fcount != 16'(fpop) || push_fire != '0;
  assign last_chunk = (32'(k_q) + 32'd1) * 32'(lanes_i) >= 32'(m_i);

  // The chunk's valid lanes: the first min(lanes, m - k*lanes).
  always_comb begin
    logic [31:0] first, nv;
    first = 32'(k_q) * 32'(lanes_i);
    nv    = 32'(m_i) > first ? 32'(m_i) - first : 32'd0;
    if (nv > 32'(lanes_i)) nv = 32'(lanes_i);
    valid = NLanes'((65'd1 << nv) - 65'd1);
  end

  // The neuron indices of the lanes whose spikes are offered to the FIFO (only then).
  // time_batched: the id names the (step, batch index) too: {k, s, neuron}.
  always_comb begin
    logic [15:0] first;
    first = 16'(32'(base_i) + 32'(kd) * 32'(lanes_i));
    push_idx = '0;
    if (push_fire != '0) begin
      for (int i = 0; i < PuMax; i++) begin
        for (int n = 0; n < NLanes; n++) begin
          push_idx[i*NLanes + n] = first + 16'(n);
          if (tb) push_idx[i*NLanes + n] = 16'({Kw'(tr_q.uk), BIw'(32'(tr_q.us) + 32'(i)), Nw'(first + 16'(n))});
        end
      end
    end
  end

  // The spikes offered to the FIFO: the chunk's fire bits at the write-back, the held ones
  // while stalled (kept apart from the sequencer so the FIFO's admission is not a loop), with
  // their signs (a signed IF layer's -1 spikes; they take the FIFO and the router like +1s).
  always_comb begin
    push_fire = '0;
    push_neg  = '0;
    if (wb_cycle && !is_out_i) begin
      push_fire[NLanes-1:0] = fire;
      push_neg[NLanes-1:0]  = fneg;
    end
    if (st_q == TbUpd && !is_out_i) begin
      push_fire = fire_all;
      push_neg  = neg_all;
    end
    if (st_q == CsStall || (Windows && st_q == TbStall)) begin
      push_fire = held_q;
      push_neg  = hneg_q;
    end
  end

  // After a chunk's last cycle: the next chunk, else the FIFO drain, else the router's last
  // hops, else the step is over (this is its last cycle).
  // (Signals, not a function: the sequencer's block must stay splittable for Verilator.)
  cstate_e tail;    // after the last chunk
  logic step_over;  // tail == CsIdle and this was the last chunk
  assign tail      = drain_more ? CsDrain : (fpop || link_busy_i) ? CsHop : CsIdle;
  assign step_over = last_chunk && tail == CsIdle;

  always_comb begin
    st_n     = st_q;
    k_n      = k_q;
    beat_d   = beat_q;
    seg_d    = seg_q;
    pos_d    = pos_q;
    row_d    = row_q;
    neg_d    = neg_q;
    hi_d     = hi_q;
    add_d    = 1'b0;
    nega_d   = nega_q;
    held_d   = held_q;
    hneg_d   = hneg_q;
    hk_d     = hk_q;
    swf_n    = swf_q;
    sbank_n  = sbank_q;
    sfifo_n  = sfifo_q;
    sdrain_n = sdrain_q;
    fired_n  = fired_q;
    tr_d     = tr_q;
    fresh_d  = 1'b0;
    chunk_clear = 1'b0;
    add         = add_q;
    wb          = 1'b0;
    vrd         = 1'b0;
    push        = 1'b0;
    rd          = 1'b0;
    rd_row      = row_q;
    kd          = k_q;
    sc_cur_seg  = seg_q;
    sc_cur_pos  = pos_q;
    last_o      = 1'b0;
    first_chunk_add_o = add_q && k_q == 16'd0;

    unique case (st_q)
      CsIdle: ;
      CsChunk, CsSpk: begin
        if (st_q == CsChunk) begin
          chunk_clear = 1'b1;
          sc_cur_seg  = '0;
          sc_cur_pos  = src_begin_i[0];
          beat_d      = '0;
          st_n        = CsSpk;
        end
        if (st_q == CsSpk && hi_q != 16'd0) begin
          rd    = 1'b1;  // the row needs more beats: the lanes wait for its words
          swf_n = swf_q + 16'd1;
        end else if (sc_found) begin
          rd     = 1'b1;  // the next spike's row, its first beat
          rd_row = src_row_i[sc_seg] + sc_idx - src_begin_i[sc_seg];
          seg_d  = sc_seg;
          pos_d  = sc_idx + 16'd1;
          row_d  = rd_row;
          neg_d  = sc_neg;
        end else begin
          st_n = CsWb;  // no more spikes (this cycle holds the last add, if any)
        end
        if (rd) begin
          if (hi_n >= wrow_bits) begin
            hi_d   = '0;
            add_d  = 1'b1;
            nega_d = (st_q == CsSpk && hi_q != 16'd0) ? neg_q : sc_neg;
          end else begin
            hi_d = hi_n;
          end
        end
      end

      CsWb, CsStall: begin
        if (st_q == CsWb && !wb_cycle) begin
          vrd     = 1'b1;  // one vmem port: the read takes it this cycle, the write the next
          beat_d  = 8'd1;
          sbank_n = sbank_q + 16'd1;
        end else begin
          if (st_q == CsWb) begin
            beat_d  = '0;
            wb      = 1'b1;
            held_d  = '0;
            hneg_d  = '0;
            if (!is_out_i) begin
              held_d[NLanes-1:0] = fire;
              hneg_d[NLanes-1:0] = fneg;
            end
            hk_d    = k_q;
          end else begin
            kd        = hk_q;
          end
          if (fits) begin
            push    = 1'b1;
            fired_n = fired_q + 16'($countones(push_fire));
            if (!last_chunk) k_n = k_q + 16'd1;
            if (last_chunk) st_n = tail;  // if/else: Icarus rejects a ?: of enum values
            else st_n = CsChunk;
            last_o = step_over;
          end else begin
            st_n    = CsStall;
            sfifo_n = sfifo_q + 16'd1;
          end
        end
      end

      CsDrain: begin
        sdrain_n = sdrain_q + 16'd1;
        if (fcount == 16'd1) st_n = CsHop;  // this cycle's pop empties the FIFO
      end

      CsHop: begin  // the router carries the core's last spikes to the farthest core
        sdrain_n = sdrain_q + 16'd1;
        if (!link_busy_i) begin
          st_n   = CsIdle;
          last_o = 1'b1;
        end
      end

      // ---------------------------------------------------------- time_batched
      TbBias: begin
        tr_d.s  = '0;
        st_n = TbLoad;
      end

      TbLoad, TbRow: begin
        if (st_q == TbLoad) begin
          tr_d.s = tr_q.s + 16'd1;
          if (tb_scan) begin  // the last load: the first row's first beat
            sc_cur_seg = '0;
            sc_cur_pos = src_begin_i[0];
          end
        end else if (hi_q != 16'd0) begin
          rd     = 1'b1;  // the row needs more beats
          swf_n  = swf_q + 16'd1;
          tr_d.pend = cur_pend;
          tr_d.pneg = cur_neg;
        end else begin  // the row is in: one (step, sample) adds it
          tr_d.pend = tb_left;
          tr_d.pneg = cur_neg;
        end
        if (tb_scan) begin
          if (sc_found) begin
            rd      = 1'b1;
            rd_row  = src_row_i[sc_seg] + sc_idx - src_begin_i[sc_seg];
            seg_d   = sc_seg;
            pos_d   = sc_idx + 16'd1;
            row_d   = rd_row;
            tr_d.qi    = sc_idx;
            fresh_d = 1'b1;
            st_n    = TbRow;
          end else begin
            tr_d.uk = '0;
            tr_d.us = '0;
            st_n = TbUpd;
          end
        end
        if (rd) hi_d = hi_n >= wrow_bits ? 16'd0 : hi_n;
      end

      TbUpd, TbStall: begin
        if (st_q == TbUpd) begin
          held_d = is_out_i ? '0 : fire_all;
          hneg_d = is_out_i ? '0 : neg_all;
        end
        if (fits) begin
          push    = 1'b1;
          fired_n = fired_q + 16'($countones(push_fire));
          if (32'(tr_q.us) + 32'(upd_i) < 32'(bs_i)) begin  // the next Pu samples of this step
            tr_d.us = tr_q.us + upd_i;
            st_n = TbUpd;
          end else if (tr_q.uk + 16'd1 < win_i) begin
            tr_d.us = '0;
            tr_d.uk = tr_q.uk + 16'd1;
            st_n = TbUpd;
          end else begin
            tr_d.s  = '0;
            st_n = TbWb;
          end
        end else begin
          st_n    = TbStall;
          sfifo_n = sfifo_q + 16'd1;
        end
      end

      TbWb: begin
        tr_d.s = tr_q.s + 16'd1;
        if (tr_q.s + 16'd1 >= bs_i) begin
          if (!last_chunk) k_n = k_q + 16'd1;
          if (last_chunk) st_n = tail;
          else st_n = TbBias;
          last_o = step_over;
        end
      end

      default: st_n = CsIdle;
    endcase
    if (tb_add && k_q == 16'd0) first_chunk_add_o = 1'b1;
  end


  // The time_batched datapath of this cycle, from the registers only (the sequencer above and
  // the spike buffer read it): which macro access, which psum entry, whether the scanner runs.
  logic [BMax-1:0] tb_left;  // the row's adds after this one
  logic [31:0]     tg_k, tg_s, tg_g, tg_p, tg_e;  // the add's first (step, sample), its group's first step, P', an entry
  logic [63:0]     pend64;  // the pending entries, zero-extended for ffs64
  logic [5:0]      pend_ffs;  // its first set bit (the upper bits unused when BMax < 64)
  logic            unused_ffs;
  assign unused_ffs = ^pend_ffs;
  always_comb begin
    tb_clr   = Windows && st_q == TbBias;
    tb_ld    = Windows && st_q == TbLoad;
    tb_upd   = Windows && st_q == TbUpd;
    tb_wb    = Windows && st_q == TbWb;
    tb_add   = Windows && st_q == TbRow && hi_q == 16'd0;
    cur_pend = fresh_q ? q_mask_i : tr_q.pend;
    cur_neg  = fresh_q ? q_neg_i : tr_q.pneg;
    tb_u     = '0;
    tb_grp   = '0;
    {tg_k, tg_s, tg_g, tg_p, tg_e} = '0;
    tb_left  = cur_pend;
    pend64   = '0;
    pend_ffs = '0;
    if (tb_add) begin
      // The first pending entry u = k * S + s names the (sample s, group k / P') whose pending
      // steps this cycle's P' adders take (P' = min(P, window); entry k * S + s is in bank
      // k mod P', so the group's entries are in distinct banks).
      pend64[BMax-1:0] = cur_pend;  // BMax <= 64 (Icarus rejects the size cast 64'(cur_pend))
      pend_ffs = snpu_pkg::ffs64(pend64);  // Icarus: no cast of a package function's result
      tb_u = Bw'(pend_ffs);
      tg_p = 32'(par_i) < 32'(win_i) ? 32'(par_i) : 32'(win_i);
      if (tg_p == 32'd0) tg_p = 32'd1;
      tg_k = '0;
      for (int k = 1; k < WMax; k++)
        if (32'(tb_u) >= 32'(k) * 32'(bs_i)) tg_k = 32'(k);
      tg_s = 32'(tb_u) - tg_k * 32'(bs_i);
      tg_g = '0;
      for (int g = 1; g < WMax; g++)
        if (tg_k >= 32'(g) * tg_p) tg_g = 32'(g) * tg_p;
      for (int j = 0; j < WMax; j++) begin
        tg_e = (tg_g + 32'(j)) * 32'(bs_i) + tg_s;
        if (32'(j) < tg_p && tg_g + 32'(j) < 32'(win_i) && tg_e < 32'(BMax)) tb_grp[tg_e[Bw-1:0]] = cur_pend[tg_e[Bw-1:0]];
      end
      tb_left = cur_pend & ~tb_grp;
    end
    // The last load, or a row's last add: the next row's first beat goes under it.
    tb_scan = (tb_ld && tr_q.s + 16'd1 >= bs_i) || (tb_add && tb_left == '0);
  end

  // A new step starts right after the last cycle of the previous one (start_i comes from the
  // controller's barrier, which reads last_o: kept in its own block).
  always_comb begin
    st_d     = st_n;
    k_d      = k_n;
    swf_d    = swf_n;
    sbank_d  = sbank_n;
    sfifo_d  = sfifo_n;
    sdrain_d = sdrain_n;
    fired_d  = fired_n;
    if (start_i) begin
      k_d      = '0;
      swf_d    = '0;
      sbank_d  = '0;
      sfifo_d  = '0;
      sdrain_d = '0;
      fired_d  = '0;
      if (m_i != 16'd0) begin
        if (tb) st_d = TbBias;
        else st_d = CsChunk;
      end else begin
        st_d = CsIdle;
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      st_q     <= CsIdle;
      k_q      <= '0;
      beat_q   <= '0;
      seg_q    <= '0;
      pos_q    <= '0;
      row_q    <= '0;
      neg_q    <= 1'b0;
      hi_q     <= '0;
      add_q    <= 1'b0;
      nega_q   <= 1'b0;
      held_q   <= '0;
      hneg_q   <= '0;
      hk_q     <= '0;
      swf_q    <= '0;
      sbank_q  <= '0;
      sfifo_q  <= '0;
      sdrain_q <= '0;
      fired_q  <= '0;
      tr_q     <= '0;
      fresh_q  <= 1'b0;
    end else begin
      st_q     <= st_d;
      k_q      <= k_d;
      beat_q   <= beat_d;
      seg_q    <= seg_d;
      pos_q    <= pos_d;
      row_q    <= row_d;
      neg_q    <= neg_d;
      hi_q     <= hi_d;
      add_q    <= add_d;
      nega_q   <= nega_d;
      held_q   <= held_d;
      hneg_q   <= hneg_d;
      hk_q     <= hk_d;
      swf_q    <= swf_d;
      sbank_q  <= sbank_d;
      sfifo_q  <= sfifo_d;
      sdrain_q <= sdrain_d;
      fired_q  <= fired_d;
      tr_q     <= tr_d;
      fresh_q  <= fresh_d;
    end
  end

  assign busy_o     = st_q != CsIdle;
  assign st_wf_o    = swf_n;
  assign st_bank_o  = sbank_n;
  assign st_fifo_o  = sfifo_n;
  assign st_drain_o = sdrain_n;
  assign fired_o    = fired_n;
  assign n_wb_o     = wb ? 16'($countones(valid)) : 16'd0;
  assign n_sat_o    = wb ? 16'($countones(sat)) : tb_upd ? 16'($countones(sat_all)) : 16'd0;
  assign n_fire_o   = is_out_i ? 16'd0 : wb ? 16'($countones(fire)) : tb_upd ? 16'($countones(fire_all)) : 16'd0;
  assign n_ld_o     = tb_ld ? 16'($countones(valid)) : 16'd0;
  assign n_tbwb_o   = tb_wb ? 16'($countones(valid)) : 16'd0;
  assign n_breg_o   = tb_clr ? 16'($countones(valid)) : 16'd0;
  assign n_wrow_o   = (tb_scan && sc_found) ? 16'($countones(valid)) : 16'd0;
  logic [15:0] n_valid, n_grp;
  assign n_valid    = 16'($countones(valid));
  assign n_grp      = 16'($countones(tb_grp));
  assign n_grp_o    = n_grp;
  assign n_add_o    = tb_add ? 16'(32'(n_valid) * 32'(n_grp)) : 16'd0;
  assign n_upd_o    = tb_upd ? 16'(32'(n_valid) * 32'(n_uact)) : 16'd0;
  assign q_en_o     = Windows && fresh_q;
  assign q_seg_o    = seg_q;
  assign q_idx_o    = tr_q.qi;

  snpu_spike_fifo #(.MaxD (MaxD), .NLanes (PuMax * NLanes)) u_fifo (
    .clk_i       (clk_i),
    .rst_ni      (rst_ni),
    .depth_i     (depth_i),
    .push_i      (push),
    .push_fire_i (push_fire),
    .push_idx_i  (push_idx),
    .push_neg_i  (push_neg),
    .fits_o      (fits),
    .count_o     (fcount),
    .pop_o       (fpop),
    .head_o      (head_o),
    .head_neg_o  (head_neg_o)
  );
  assign pop_o = fpop;

  // The memory macros: row r holds word r of every lane. The weight row is read in the add
  // cycles, the bias and vmem rows in the write-back; the host writes one lane's word.
  logic [NLanes-1:0]      host_mask;
  logic [NLanes*16-1:0]   w_row;
  logic [NLanes*32-1:0]   b_row;
  logic [NLanes*48-1:0]   v_row, v_new;
  logic [NEts:0][VAw-1:0] xaddr;
  logic [NEts:0][5:0]     xlane;
  logic [NEts:0][47:0]    xdata;
  logic [15:0]            w_xr_unused;  // no extra read ports on weight and bias macros
  logic [31:0]            b_xr_unused;
  logic                   v_host;
  logic [NLanes*48-1:0]   v_cap_q, v_use;  // one port: the row read in the cycle before the write

  always_ff @(posedge clk_i) begin
    if (vrd) v_cap_q <= v_row;
  end
  assign v_use = vports_i >= 2'd2 ? v_row : v_cap_q;

  always_comb begin
    host_mask = NLanes'(64'd1 << host_lane_i);
  end

  snpu_sram #(.Width(16), .Depth(WDepth), .NLanes(NLanes), .Clearable(1'b0), .NXRd(0),
              .SyncRead(1'b1)) u_wmem (
    .clk_i    (clk_i),
    .rst_ni   (rst_ni),
    .clr_i    (1'b0),
    .we_i     (host_we_i && host_sel_i == 2'd0),
    .waddr_i  (host_addr_i[WAw-1:0]),
    .wmask_i  (host_mask),
    .wdata_i  ({NLanes{host_data_i[15:0]}}),
    .rd_en_i  (rd),
    .rmask_i  (rmask),
    .raddr_i  (waddr),
    .rdata_o  (w_row),
    .xraddr_i (WAw'(0)),
    .xlane_i  (6'd0),
    .xrdata_o (w_xr_unused)
  );

  snpu_sram #(.Width(32), .Depth(BDepth), .NLanes(NLanes), .Clearable(1'b0), .NXRd(0),
              .SyncRead(1'b1)) u_bmem (
    .clk_i    (clk_i),
    .rst_ni   (rst_ni),
    .clr_i    (1'b0),
    .we_i     (host_we_i && host_sel_i == 2'd1),
    .waddr_i  (host_addr_i[BAw-1:0]),
    .wmask_i  (host_mask),
    .wdata_i  ({NLanes{host_data_i[31:0]}}),
    .rd_en_i  (chunk_clear || tb_clr),
    .rmask_i  ({NLanes{1'b1}}),
    .raddr_i  (baddr),
    .rdata_o  (b_row),
    .xraddr_i (BAw'(0)),
    .xlane_i  (6'd0),
    .xrdata_o (b_xr_unused)
  );

  // Write port: the neuron write-back of the chunk's valid lanes while running, the host DMA
  // otherwise. Read ports: the datapath row, the host (read-back of acc) and one per ETS lane.
  assign v_host   = host_we_i && host_sel_i == 2'd2;
  assign xaddr[0] = host_vaddr_i;
  assign xlane[0] = host_rlane_i;
  for (genvar e = 0; e < NEts; e++) begin : g_ets
    assign xaddr[e+1] = ets_vaddr_i[e];
    assign xlane[e+1] = ets_lane_i;
    assign ets_state_o[e*48 +: 48] = xdata[e+1];
  end
  assign host_state_o = xdata[0];

  snpu_sram #(.Width(48), .Depth(VDepth), .NLanes(NLanes), .Clearable(1'b1), .NXRd(NEts + 1)) u_vmem (
    .clk_i    (clk_i),
    .rst_ni   (rst_ni),
    .clr_i    (clr_i),
    .we_i     (wb || tb_wb || v_host),
    .waddr_i  ((wb || tb_wb) ? vaddr : host_addr_i[VAw-1:0]),
    .wmask_i  ((wb || tb_wb) ? valid : host_mask),
    .wdata_i  (wb ? v_new : tb_wb ? m_row : {NLanes{host_data_i}}),
    .rd_en_i  ((wb && vports_i >= 2'd2) || vrd || tb_ld),
    .rmask_i  ({NLanes{1'b1}}),
    .raddr_i  (vaddr),
    .rdata_o  (v_row),
    .xraddr_i (xaddr),
    .xlane_i  (xlane),
    .xrdata_o (xdata)
  );

  // time_batched lane state (docs/architecture.md, "Dataflows" and "Parallel steps"), two
  // register files whose row holds a word per lane: the membrane file (SMax entries: sample s
  // of the batch; Pu update units read and write Pu entries of it per cycle) and the psum file
  // (BMax entries: (step, sample) k * S + s, flash-cleared per chunk through its valid bits;
  // banked by k mod P', so an add cycle's P' entries, one (sample, group), are written by P'
  // adders in P' banks, and an update cycle's Pu entries, Pu samples of one step, are read).
  // The bias stays in the bias macro's output register and the weight row in the weight macro's.
  logic [NLanes*48-1:0] m_row;                   // the membrane file's row of the write-back
  logic [PuMax-1:0][NLanes*48-1:0] m_rd, vn_rd;  // update unit i: its membranes, its results
  logic [PuMax-1:0][NLanes*32-1:0] p_rd;         // and its psums

  if (Windows) begin : g_files
    logic [NLanes*48-1:0] mf_q [SMax];
    logic [NLanes*32-1:0] pf_q [BMax];
    logic [BMax-1:0]      pv_q;

    for (genvar u = 0; u < SMax; u++) begin : g_mentry
      logic                 m_we;
      logic [NLanes*48-1:0] m_wd;
      always_comb begin
        m_we = tb_ld && 32'(tr_q.s) == u;
        m_wd = v_row;
        for (int i = 0; i < PuMax; i++) begin
          if (uact[i] && 32'(tr_q.us) + 32'(i) == u) begin
            m_we = 1'b1;
            m_wd = vn_rd[i];
          end
        end
      end
      always_ff @(posedge clk_i) begin
        if (m_we) mf_q[u] <= m_wd;
      end
    end

    for (genvar u = 0; u < BMax; u++) begin : g_entry
      logic [NLanes*32-1:0] p_wd;
      always_comb begin
        for (int n = 0; n < NLanes; n++) begin
          logic [31:0] old;
          old = pv_q[u] ? pf_q[u][n*32 +: 32] : 32'd0;
          p_wd[n*32 +: 32] = cur_neg[u] ? old - 32'($signed(w_row[n*16 +: 16]))
                                        : old + 32'($signed(w_row[n*16 +: 16]));
        end
      end
      always_ff @(posedge clk_i) begin
        if (tb_grp[u]) pf_q[u] <= p_wd;
      end
    end

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) pv_q <= '0;
      else if (tb_clr) pv_q <= '0;
      else pv_q <= pv_q | tb_grp;
    end

    always_comb begin
      m_row = tb_wb ? mf_q[tr_q.s[BIw-1:0]] : '0;
      for (int i = 0; i < PuMax; i++) begin
        logic [Bw-1:0]  pe;
        logic [BIw-1:0] me;
        pe = Bw'(32'(upd_u) + 32'(i));
        me = BIw'(32'(tr_q.us) + 32'(i));
        m_rd[i] = uact[i] ? mf_q[me] : '0;
        p_rd[i] = (uact[i] && pv_q[pe]) ? pf_q[pe] : '0;
      end
    end
  end else begin : g_no_files  // the event model: no lane files
    logic unused_files;
    assign unused_files = ^{tb_u, upd_u, tb_p, tb_grp, cur_neg, bl_i, q_mask_i, q_neg_i, bs_i, win_i, par_i, upd_i,
                            uact, vn_rd};
    assign m_row = '0;
    assign m_rd  = '0;
    assign p_rd  = '0;
  end

  // The lanes: an AC lane and the neuron update (evaluated only in the write-back, or in a
  // time_batched update from the lane files: update unit 0 here, units 1 .. PuMax-1 below).
  for (genvar n = 0; n < NLanes; n++) begin : g_lane
    logic signed [31:0] psum;
    logic               lfire, lneg, lsat;

    snpu_ac_lane u_lane (
      .clk_i    (clk_i),
      .rst_ni   (rst_ni),
      .clear_i  (chunk_clear),
      .add_i    (add),
      .neg_i    (nega_q),
      .weight_i (w_row[n*16 +: 16]),
      .psum_o   (psum)
    );

    snpu_neuron u_neuron (
      .en_i        (wb || uact[0]),
      .is_out_i    (is_out_i),
      .sgn_i       (sgn_i),
      .vmem_bits_i (vmem_bits_i),
      .thr_exp_i   (thr_exp_i),
      .state_i     (tb_upd ? m_rd[0][n*48 +: 48] : v_use[n*48 +: 48]),
      .bias_i      (b_row[n*32 +: 32]),
      .psum_i      (tb_upd ? p_rd[0][n*32 +: 32] : psum),
      .state_o     (v_new[n*48 +: 48]),
      .fire_o      (lfire),
      .neg_o       (lneg),
      .sat_o       (lsat)
    );

    assign fire[n] = lfire && valid[n];
    assign fneg[n] = lneg && valid[n];
    assign sat[n]  = lsat && valid[n];
  end
  assign vn_rd[0] = v_new;
  assign fire_all[NLanes-1:0] = fire;
  assign neg_all[NLanes-1:0]  = fneg;
  assign sat_all[NLanes-1:0]  = sat;

  for (genvar i = 1; i < PuMax; i++) begin : g_unit
    for (genvar n = 0; n < NLanes; n++) begin : g_ulane
      logic lfire, lneg, lsat;
      snpu_neuron u_neuron (
        .en_i        (uact[i]),
        .is_out_i    (is_out_i),
        .sgn_i       (sgn_i),
        .vmem_bits_i (vmem_bits_i),
        .thr_exp_i   (thr_exp_i),
        .state_i     (m_rd[i][n*48 +: 48]),
        .bias_i      (b_row[n*32 +: 32]),
        .psum_i      (p_rd[i][n*32 +: 32]),
        .state_o     (vn_rd[i][n*48 +: 48]),
        .fire_o      (lfire),
        .neg_o       (lneg),
        .sat_o       (lsat)
      );
      assign fire_all[i*NLanes + n] = lfire && valid[n] && uact[i];
      assign neg_all[i*NLanes + n]  = lneg && valid[n] && uact[i];
      assign sat_all[i*NLanes + n]  = lsat && valid[n] && uact[i];
    end
  end

endmodule
