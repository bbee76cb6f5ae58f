// The ETS early-exit unit (docs/isa.md, ETS; the paper's Eq. 21 in hardware form). One sample
// per cycle, in ray order. Per ray, L = sum sigma_q * delta_q in log space (u63, saturating):
//   sigma_q = max(acc, 0); stop = sigma_q == 0 || L >= tau; L = sat_u63(L + sigma_q * delta)
// An inactive sample leaves L unchanged and is not decided again.
module snpu_ets (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               step_i,       // one sample is presented this cycle
  input  logic               ray_start_i,  // it is sample 0 of its ray: L starts at 0
  input  logic               active_i,     // the sample is active (takes part)
  input  logic signed [47:0] acc_i,
  input  logic [15:0]        delta_i,
  input  logic [63:0]        tau_i,
  output logic               stop_o,       // valid with step_i && active_i
  output logic [63:0]        logt_o
);

  localparam logic [63:0] LogTMax = 64'h7fff_ffff_ffff_ffff;

  logic [63:0] l_d, l_q, l_cur;
  logic [46:0] sigma;
  logic [64:0] sum;

  always_comb begin
    l_cur  = ray_start_i ? 64'd0 : l_q;
    sigma  = acc_i[47] ? 47'd0 : acc_i[46:0];
    stop_o = (sigma == 47'd0) || (l_cur >= tau_i);
    sum    = 65'(l_cur) + 65'(64'(sigma) * 64'(delta_i));
    l_d    = l_q;
    if (step_i) begin
      l_d = l_cur;
      if (active_i) begin
        l_d = (sum > 65'(LogTMax)) ? LogTMax : sum[63:0];
      end
    end
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      l_q <= '0;
    end else begin
      l_q <= l_d;
    end
  end

  assign logt_o = l_q;

endmodule
