// The output unit: the host read port. After HALT the host reads acc of the OUT neurons
// (vmem banks, addressed {core, lane, local}), t_act, the continue mask and the counters.
module snpu_out #(
  parameter int NCores = 2,
  parameter int NLanes = 4
) (
  input  logic [3:0]                           host_rsel_i,
  input  logic [31:0]                          host_raddr_i,
  input  logic [63:0]                          ctrl_rdata_i,
  input  logic [NCores*48-1:0]                 state_i,  // core c at c*48 (its lane of the address)
  output logic [63:0]                          host_rdata_o
);

  logic [5:0]  core, lane;
  logic [47:0] word;
  assign core = host_raddr_i[31:26];
  assign lane = host_raddr_i[25:20];

  always_comb begin
    host_rdata_o = ctrl_rdata_i;
    word = '0;
    if (host_rsel_i == snpu_pkg::RdState) begin
      host_rdata_o = '0;
      if (32'(core) < NCores && 32'(lane) < NLanes) begin
        // Sign-extended: acc and vmem are signed.
        word = state_i[32'(core) * 48 +: 48];
        host_rdata_o = {{16{word[47]}}, word};
      end
    end
  end

endmodule
