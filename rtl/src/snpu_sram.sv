// Inferred single-write, single-read memory with an asynchronous read port (a register-file
// style macro, so a read and the dependent update fit in one cycle as the cycle model assumes).
// With Clearable = 1 a valid bit per word gives the one-cycle flash clear that CLR needs
// (docs/isa.md: CLR clears all per-sample state); cleared words read as 0.
module snpu_sram #(
  parameter int Width     = 32,
  parameter int Depth     = 64,
  parameter bit Clearable = 1'b0,
  parameter int NXRd      = 0,     // extra read ports (the ETS lanes read the vmem banks)
  localparam int NX = (NXRd > 0) ? NXRd : 1,
  localparam int Aw = (Depth > 1) ? $clog2(Depth) : 1
) (
  input  logic             clk_i,
  input  logic             rst_ni,
  input  logic             clr_i,
  input  logic             we_i,
  input  logic [Aw-1:0]    waddr_i,
  input  logic [Width-1:0] wdata_i,
  input  logic [Aw-1:0]    raddr_i,
  output logic [Width-1:0] rdata_o,
  input  logic [NX-1:0][Aw-1:0]    xraddr_i,
  output logic [NX-1:0][Width-1:0] xrdata_o
);

  logic [Width-1:0] mem_q [Depth];

  always_ff @(posedge clk_i) begin
    if (we_i) begin
      mem_q[waddr_i] <= wdata_i;
    end
  end

  if (Clearable) begin : g_valid
    logic [Depth-1:0] valid_q;
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        valid_q <= '0;
      end else if (clr_i) begin
        valid_q <= '0;
      end else if (we_i) begin
        valid_q[waddr_i] <= 1'b1;
      end
    end
    assign rdata_o = valid_q[raddr_i] ? mem_q[raddr_i] : '0;
    for (genvar x = 0; x < NX; x++) begin : g_x
      assign xrdata_o[x] = (x < NXRd && valid_q[xraddr_i[x]]) ? mem_q[xraddr_i[x]] : '0;
    end
  end else begin : g_plain
    assign rdata_o = mem_q[raddr_i];
    for (genvar x = 0; x < NX; x++) begin : g_x
      assign xrdata_o[x] = (x < NXRd) ? mem_q[xraddr_i[x]] : '0;
    end
  end

endmodule
