// Shared types and the fixed-point primitives of docs/numerics.md, written once for the RTL.
// The C++ twins are in compiler/isa/numerics.hpp; the formulas here must stay identical.
package snpu_pkg;

  // ISA opcodes, docs/isa.md "Instructions": op = w[31:26].
  typedef enum logic [5:0] {
    OpNop   = 6'h00,
    OpHalt  = 6'h01,
    OpClr   = 6'h02,
    OpSett  = 6'h03,
    OpEnc   = 6'h04,
    OpLayer = 6'h05,
    OpLoop  = 6'h06,
    OpEts   = 6'h07,
    OpWin   = 6'h08   // docs/isa.md "Windows": W = w[25:13], B = w[12:0]
  } op_e;

  // Host write spaces (rtl/tb/rtl_backend.cpp lays the memories out, docs/verification.md).
  localparam logic [3:0] SpCode   = 4'd0;  // addr: word index
  localparam logic [3:0] SpLayer  = 4'd1;  // addr: layer*32 + field (LdKind..LdSeg)
  localparam logic [3:0] SpCfg    = 4'd2;  // addr: CfgSeed..CfgHopRegs
  localparam logic [3:0] SpRate   = 4'd3;  // addr: p*MaxIn + i
  localparam logic [3:0] SpSample = 4'd4;  // addr: p; data[31:0] sample_id, data[47:32] delta
  localparam logic [3:0] SpWeight = 4'd5;  // addr: {core[31:26], lane[25:20], local[19:0]}
  localparam logic [3:0] SpBias   = 4'd6;  // same packing
  localparam logic [3:0] SpState  = 4'd7;  // same packing (host reads acc/vmem here)

  // Host read spaces.
  localparam logic [3:0] RdStatus  = 4'd0;  // {busy, done}
  localparam logic [3:0] RdCounter = 4'd1;  // addr: counter index (CntCycles..)
  localparam logic [3:0] RdTact    = 4'd2;  // addr: p
  localparam logic [3:0] RdState   = 4'd3;  // addr packed as SpState
  localparam logic [3:0] RdActive  = 4'd4;  // addr: p
  localparam logic [3:0] RdLayerCnt = 4'd5; // addr: layer*2 + {0: spikes, 1: ac}
  localparam logic [3:0] RdCoreBusy = 4'd6; // addr: core

  // Layer descriptor fields (host-expanded: nc, chunks and the per-lane bases are the
  // host DMA's layout of the descriptor's w_off / b_off over cores and lanes).
  localparam int LdKind   = 0;
  localparam int LdNout   = 1;
  localparam int LdThr    = 2;
  localparam int LdNc     = 3;
  localparam int LdChunks = 4;
  localparam int LdWBase  = 5;
  localparam int LdBBase  = 6;
  localparam int LdVBase  = 7;
  localparam int LdNsrc   = 8;
  localparam int LdSeg    = 9;   // + 5*s + {0 kind, 1 layer, 2 begin, 3 n, 4 row}
  localparam int LdFields = 32;

  // Configuration registers.
  localparam int CfgSeed    = 0;
  localparam int CfgCoding  = 1;
  localparam int CfgTau     = 2;
  localparam int CfgNin     = 3;
  localparam int CfgVbits   = 4;
  localparam int CfgRays    = 5;
  localparam int CfgSpr     = 6;
  localparam int CfgCores   = 7;
  localparam int CfgLanes   = 8;
  localparam int CfgEncLanes = 9;
  // Structure straps (docs/architecture.md, "Cycle model contract"): sizes of the macros and
  // the interconnect that the cycles follow from; none of them is a count of cycles.
  localparam int CfgWBits   = 10;  // weight_bits: the width of a weight in the weight macro
  localparam int CfgVPorts  = 11;  // vmem_sram.ports
  localparam int CfgDepth   = 12;  // spike FIFO depth D
  localparam int CfgTopo    = 13;  // router.topology: 0 crossbar, 1 ring, 2 mesh
  localparam int CfgEtsLanes = 14;
  localparam int CfgWWidth  = 15;  // weight_sram.width_bits: one bank's word
  localparam int CfgWBanks  = 16;  // weight_sram.banks
  localparam int CfgHopRegs = 17;  // router.hop_cycles: link registers per hop
  localparam int CfgPar     = 18;  // time_batch.parallel_steps P: adders per lane (windowed model)
  localparam int CfgUpd     = 19;  // time_batch.update_units Pu: neuron-update units per lane
  localparam int CfgNum     = 20;

  // Performance counters, in the order of sim::Counters where they exist; stalls and busy
  // cycles use the keys of docs/architecture.md (v1.1).
  localparam int CntCycles     = 0;
  localparam int CntSteps      = 1;   // sample_steps
  localparam int CntInSpikes   = 2;
  localparam int CntSpikes     = 3;
  localparam int CntAc         = 4;
  localparam int CntBias       = 5;
  localparam int CntSat        = 6;
  localparam int CntEtsStop    = 7;
  localparam int CntEtsCont    = 8;
  localparam int CntWReads     = 9;
  localparam int CntVReads     = 10;
  localparam int CntVWrites    = 11;
  localparam int CntRng        = 12;
  localparam int CntStWf       = 13;  // stalls: weight_fetch
  localparam int CntStBank     = 14;  // bank_conflict
  localparam int CntStFifo     = 15;  // fifo_full
  localparam int CntStDrain    = 16;  // spike_drain
  localparam int CntStEts      = 17;  // ets_wait
  localparam int CntBusyCtrl   = 18;  // busy: controller
  localparam int CntBusyEnc    = 19;  // encoder
  localparam int CntBusyRouter = 20;  // router
  localparam int CntBusyEts    = 21;  // ets
  // Counters::reuse of the time_batched dataflow (docs/architecture.md, "Dataflows").
  localparam int CntBiasReads  = 22;  // bias_reads
  localparam int CntWregR      = 23;  // weight_reg_reads
  localparam int CntWregW      = 24;  // weight_reg_writes
  localparam int CntPsum       = 25;  // psum_reads = psum_writes
  localparam int CntVregR      = 26;  // vmem_reg_reads
  localparam int CntVregW      = 27;  // vmem_reg_writes
  localparam int CntNum        = 28;

  localparam int AccBits = 48;

  // Index of the lowest set bit of a 64-bit word (0 when none): a 6-level priority tree (at
  // level k, if the low 2^k bits are all 0, bit k of the index is set and they are shifted
  // out), the word-wise find-first-set of the controller's and the cores' searches.
  function automatic logic [5:0] ffs64(input logic [63:0] w);
    logic [5:0]  r;
    logic [63:0] x;
    r = '0;
    x = w;
    for (int k = 5; k >= 0; k--) begin
      if ((x & ((64'd1 << (1 << k)) - 64'd1)) == 64'd0) begin
        r[k] = 1'b1;
        x = x >> (1 << k);
      end
    end
    return r;
  endfunction

  // docs/numerics.md, Encoder: the counter-based hash.
  function automatic logic [31:0] mix32(input logic [31:0] x);
    logic [31:0] h;
    h = x;
    h = h ^ (h >> 16);
    h = h * 32'h7feb352d;
    h = h ^ (h >> 15);
    h = h * 32'h846ca68b;
    h = h ^ (h >> 16);
    return h;
  endfunction

  function automatic logic [31:0] hash32(input logic [31:0] seed, input logic [31:0] s,
                                         input logic [31:0] i, input logic [31:0] t);
    return mix32(mix32(mix32(mix32(seed) ^ s) ^ i) ^ t);
  endfunction

endpackage
