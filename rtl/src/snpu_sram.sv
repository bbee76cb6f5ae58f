// One memory macro of a core: Depth rows of NLanes words of Width bits, one word per AC lane
// (word n of row r is lane n's word r), with a lane-masked write port and a row read port.
// SyncRead = 1 (the weight and bias macros): a synchronous read, the lanes of rmask_i take
// their word into the output register at the edge and hold it until their next read (the
// weight macro's banks deliver a row in beats, docs/architecture.md). SyncRead = 0 (the vmem):
// an asynchronous register-file read, so a two-ported vmem reads and writes back a row in one
// cycle; the read is enabled only in the cycles whose data is used (rd_en_i; a disabled port
// reads 0), so idle lanes cost nothing. NXRd extra read ports each
// return one lane's word (the ETS lanes and the host read the vmem macro). With
// Clearable = 1 a valid bit per word gives the one-cycle flash clear that CLR needs
// (docs/isa.md: CLR clears all per-sample state); cleared words read as 0.
module snpu_sram #(
  parameter int Width     = 32,
  parameter int Depth     = 64,
  parameter int NLanes    = 4,
  parameter bit Clearable = 1'b0,
  parameter int NXRd      = 0,     // extra single-word read ports
  parameter bit SyncRead  = 1'b0,
  localparam int NX = (NXRd > 0) ? NXRd : 1,
  localparam int Aw = (Depth > 1) ? $clog2(Depth) : 1,
  localparam int RW = NLanes * Width
) (
  input  logic                     clk_i,
  input  logic                     rst_ni,
  input  logic                     clr_i,
  input  logic                     we_i,
  input  logic [Aw-1:0]            waddr_i,
  input  logic [NLanes-1:0]        wmask_i,   // lanes whose word the write replaces
  input  logic [RW-1:0]            wdata_i,
  input  logic                     rd_en_i,
  input  logic [NLanes-1:0]        rmask_i,   // SyncRead: lanes that take the word
  input  logic [Aw-1:0]            raddr_i,
  output logic [RW-1:0]            rdata_o,
  input  logic [NX-1:0][Aw-1:0]    xraddr_i,
  input  logic [NX-1:0][5:0]       xlane_i,
  output logic [NX-1:0][Width-1:0] xrdata_o
);

  logic [RW-1:0] mem_q [Depth];

  // A bit-masked write of the row (the macro's per-lane write enables).
  function automatic logic [RW-1:0] merge(input logic [RW-1:0] old, input logic [NLanes-1:0] m,
                                          input logic [RW-1:0] d);
    logic [RW-1:0] r;
    r = old;
    for (int ln = 0; ln < NLanes; ln++) begin
      if (m[ln]) r[ln*Width +: Width] = d[ln*Width +: Width];
    end
    return r;
  endfunction

  always_ff @(posedge clk_i) begin
    if (we_i) begin
      mem_q[waddr_i] <= merge(mem_q[waddr_i], wmask_i, wdata_i);
    end
  end

  if (Clearable) begin : g_valid
    logic [Depth*NLanes-1:0] valid_q;
    logic                    unused_rmask;
    assign unused_rmask = ^rmask_i;
    logic [NLanes-1:0]       rvalid;
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        valid_q <= '0;
      end else if (clr_i) begin
        valid_q <= '0;
      end else if (we_i) begin
        // Bit by bit (a part-select that reads valid_q would make Verilator copy all of it).
        for (int ln = 0; ln < NLanes; ln++) begin
          if (wmask_i[ln]) valid_q[32'(waddr_i) * NLanes + ln] <= 1'b1;
        end
      end
    end
    always_comb begin
      rdata_o = '0;
      rvalid  = '0;
      if (rd_en_i) begin
        rvalid = valid_q[32'(raddr_i) * NLanes +: NLanes];
        for (int ln = 0; ln < NLanes; ln++) begin
          if (rvalid[ln]) rdata_o[ln*Width +: Width] = mem_q[raddr_i][ln*Width +: Width];
        end
      end
    end
    for (genvar x = 0; x < NX; x++) begin : g_x
      assign xrdata_o[x] = (x < NXRd && 32'(xlane_i[x]) < NLanes &&
                            valid_q[32'(xraddr_i[x]) * NLanes + 32'(xlane_i[x])]) ?
                           mem_q[xraddr_i[x]][32'(xlane_i[x]) * Width +: Width] : '0;
    end
  end else if (SyncRead) begin : g_sync
    logic [RW-1:0] rdata_q;
    always_ff @(posedge clk_i) begin
      if (rd_en_i) rdata_q <= merge(rdata_q, rmask_i, mem_q[raddr_i]);
    end
    assign rdata_o = rdata_q;
    for (genvar x = 0; x < NX; x++) begin : g_x
      logic unused_x;
      assign unused_x    = ^{xraddr_i[x], xlane_i[x]};
      assign xrdata_o[x] = '0;  // no extra read ports on a synchronous macro
    end
  end else begin : g_plain
    logic unused_rmask;
    assign unused_rmask = ^rmask_i;
    assign rdata_o = rd_en_i ? mem_q[raddr_i] : '0;
    for (genvar x = 0; x < NX; x++) begin : g_x
      assign xrdata_o[x] = (x < NXRd && 32'(xlane_i[x]) < NLanes) ?
                           mem_q[xraddr_i[x]][32'(xlane_i[x]) * Width +: Width] : '0;
    end
  end

endmodule
