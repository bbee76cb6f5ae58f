// One neuron core: NLanes AC lanes, each with its own bank of the weight SRAM, the bias SRAM
// and the vmem SRAM (the vmem bank holds v of IF layers and acc of OUT layers, 48 bit).
// Lane n of chunk k owns the core-local neuron j = k*lanes + n (docs/architecture.md: a core
// owns a contiguous block of a layer's neurons). All lanes see the same addresses, so a
// chunk of a weight row, bias or vmem is one access per lane.
module snpu_core #(
  parameter int NLanes  = 4,
  parameter int WDepth  = 1024,
  parameter int BDepth  = 64,
  parameter int VDepth  = 1024,
  localparam int WAw = $clog2(WDepth),
  localparam int BAw = $clog2(BDepth),
  localparam int VAw = $clog2(VDepth)
) (
  input  logic                      clk_i,
  input  logic                      rst_ni,
  input  logic                      clr_i,          // CLR: flash-clear the vmem banks
  // Datapath control, from the controller.
  input  logic                      chunk_clear_i,
  input  logic                      add_i,
  input  logic                      neg_i,
  input  logic [WAw-1:0]            waddr_i,
  input  logic [BAw-1:0]            baddr_i,
  input  logic [VAw-1:0]            vaddr_i,
  input  logic                      wb_i,
  input  logic [NLanes-1:0]         lane_valid_i,
  input  logic                      is_out_i,
  input  logic [5:0]                vmem_bits_i,
  input  logic [5:0]                thr_exp_i,
  output logic [NLanes-1:0]         fire_o,
  output logic [NLanes-1:0]         sat_o,
  output logic [NLanes*48-1:0]      state_o,        // vmem bank read data at vaddr_i, lane n at n*48
  // Host DMA write port.
  input  logic                      host_we_i,
  input  logic [1:0]                host_sel_i,     // 0 weight, 1 bias, 2 vmem
  input  logic [5:0]                host_lane_i,
  input  logic [19:0]               host_addr_i,
  input  logic [47:0]               host_data_i
);

  for (genvar n = 0; n < NLanes; n++) begin : g_lane
    logic signed [15:0] weight;
    logic signed [31:0] bias;
    logic signed [31:0] psum;
    logic [47:0]        state_rd;
    logic [47:0]        state_new;
    logic               fire, sat;
    logic               host_lane;
    logic               v_we;
    logic [VAw-1:0]     v_waddr;
    logic [47:0]        v_wdata;

    assign host_lane = host_we_i && (host_lane_i == 6'(n));

    snpu_sram #(.Width(16), .Depth(WDepth), .Clearable(1'b0)) u_wmem (
      .clk_i   (clk_i),
      .rst_ni  (rst_ni),
      .clr_i   (1'b0),
      .we_i    (host_lane && host_sel_i == 2'd0),
      .waddr_i (host_addr_i[WAw-1:0]),
      .wdata_i (host_data_i[15:0]),
      .raddr_i (waddr_i),
      .rdata_o (weight)
    );

    snpu_sram #(.Width(32), .Depth(BDepth), .Clearable(1'b0)) u_bmem (
      .clk_i   (clk_i),
      .rst_ni  (rst_ni),
      .clr_i   (1'b0),
      .we_i    (host_lane && host_sel_i == 2'd1),
      .waddr_i (host_addr_i[BAw-1:0]),
      .wdata_i (host_data_i[31:0]),
      .raddr_i (baddr_i),
      .rdata_o (bias)
    );

    // The write port is the neuron write-back while running, the host DMA otherwise.
    assign v_we    = (wb_i && lane_valid_i[n]) || (host_lane && host_sel_i == 2'd2);
    assign v_waddr = wb_i ? vaddr_i : host_addr_i[VAw-1:0];
    assign v_wdata = wb_i ? state_new : host_data_i;

    snpu_sram #(.Width(48), .Depth(VDepth), .Clearable(1'b1)) u_vmem (
      .clk_i   (clk_i),
      .rst_ni  (rst_ni),
      .clr_i   (clr_i),
      .we_i    (v_we),
      .waddr_i (v_waddr),
      .wdata_i (v_wdata),
      .raddr_i (vaddr_i),
      .rdata_o (state_rd)
    );

    snpu_ac_lane u_lane (
      .clk_i    (clk_i),
      .rst_ni   (rst_ni),
      .clear_i  (chunk_clear_i),
      .add_i    (add_i),
      .neg_i    (neg_i),
      .weight_i (weight),
      .psum_o   (psum)
    );

    snpu_neuron u_neuron (
      .is_out_i    (is_out_i),
      .vmem_bits_i (vmem_bits_i),
      .thr_exp_i   (thr_exp_i),
      .state_i     (state_rd),
      .bias_i      (bias),
      .psum_i      (psum),
      .state_o     (state_new),
      .fire_o      (fire),
      .sat_o       (sat)
    );

    assign fire_o[n]  = fire && lane_valid_i[n];
    assign sat_o[n]   = sat && lane_valid_i[n];
    assign state_o[n*48 +: 48] = state_rd;
  end

endmodule
