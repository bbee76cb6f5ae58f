// The spike router (docs/architecture.md, "Router"): every core has its own broadcast path,
// a chain of link registers, hop_regs_i per hop, through which the spike ids it pops from the
// core's FIFO (one per cycle) move one register per cycle, each with its sign (1: a -1 spike of
// a signed IF layer; a link register holds {sign, id}). The path of core c is as long as
// the hops from c to the farthest core on the strapped topology (crossbar 1, unidirectional
// ring cores-1, XY mesh the largest Manhattan distance), decoded from the straps at start_i;
// a spike id leaves the last register into the spike buffer. A spike popped in cycle X is
// delivered during cycle X + hops_c * hop_regs. busy_o[c]: a spike of core c is still on its
// path after this cycle (the core's step ends when it is not).
module snpu_router #(
  parameter int NCores   = 2,
  parameter int MaxLinks = 16   // link registers per path (>= hops * hop_regs, checked by the host)
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  input  logic                    start_i,      // decode the straps (a run starts)
  input  logic [1:0]              topo_i,       // 0 crossbar, 1 ring, 2 mesh
  input  logic [3:0]              hop_regs_i,   // router.hop_cycles
  input  logic [6:0]              cores_i,
  input  logic [NCores-1:0]       in_valid_i,
  input  logic [NCores-1:0][15:0] in_idx_i,
  input  logic [NCores-1:0]       in_neg_i,
  output logic [NCores-1:0]       out_valid_o,
  output logic [NCores-1:0][15:0] out_idx_o,
  output logic [NCores-1:0]       out_neg_o,
  output logic [NCores-1:0]       busy_o
);

  localparam int Lw = $clog2(MaxLinks + 1);
  localparam int Iw = $clog2(MaxLinks);  // MaxLinks is a power of two

  // Hops from core c to the farthest of the n cores (arch::broadcast_hops_from).
  function automatic logic [7:0] hops_from(input logic [1:0] topo, input logic [6:0] n, input int c);
    logic [7:0] s, x, y, h, dx, dy;
    logic [NCores-1:0][7:0] px, py;  // mesh coordinates of every core
    if (n <= 7'd1 || topo == 2'd0) return 8'd1;
    if (topo == 2'd1) return 8'(n - 7'd1);
    s = 8'd1;
    for (int k = 1; k < 12; k++) begin
      if (32'(k * k) < 32'(n)) s = 8'(k + 1);
    end
    x = '0;
    y = '0;
    for (int d = 0; d < NCores; d++) begin
      px[d] = x;
      py[d] = y;
      x = x + 8'd1;
      if (x == s) begin
        x = '0;
        y = y + 8'd1;
      end
    end
    h = 8'd1;
    for (int d = 0; d < NCores; d++) begin
      dx = px[d] > px[c] ? px[d] - px[c] : px[c] - px[d];
      dy = py[d] > py[c] ? py[d] - py[c] : py[c] - py[d];
      if (32'(d) < 32'(n) && dx + dy > h) h = dx + dy;
    end
    return h;
  endfunction

  for (genvar c = 0; c < NCores; c++) begin : g_path
    logic [Lw-1:0]       len_q;     // link registers of this path
    logic [MaxLinks-1:0] v_q;       // register r holds a spike id
    logic [MaxLinks-1:0] stay;      // registers 0 .. len-2: still on the path next cycle
    logic [16:0]         idx_q [MaxLinks];  // {sign, id}

    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) begin
        len_q <= Lw'(1);
        v_q   <= '0;
      end else begin
        if (start_i) len_q <= Lw'(32'(hops_from(topo_i, cores_i, c)) * 32'(hop_regs_i));
        v_q <= {v_q[MaxLinks-2:0], in_valid_i[c]};
      end
    end
    always_ff @(posedge clk_i) begin
      if (in_valid_i[c] || v_q != '0) begin
        idx_q[0] <= {in_neg_i[c], in_idx_i[c]};
        for (int r = 1; r < MaxLinks; r++) idx_q[r] <= idx_q[r-1];
      end
    end

    assign stay           = MaxLinks'((64'd1 << (len_q - Lw'(1))) - 64'd1);
    assign out_valid_o[c] = v_q[Iw'(len_q - Lw'(1))];
    assign out_idx_o[c]   = idx_q[Iw'(len_q - Lw'(1))][15:0];
    assign out_neg_o[c]   = idx_q[Iw'(len_q - Lw'(1))][16];
    assign busy_o[c]      = (v_q & stay) != '0;
  end

endmodule
