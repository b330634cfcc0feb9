// Bench wrapper: a one-entry input FIFO, the transition absorber, a two-entry output FIFO.
module wrap_absorber #(
  parameter C = 3, parameter XB = 12, parameter YB = 12, parameter ENABLE = 1,
  parameter RB = YB + 2 * XB + C * (XB + 8 + XB + 16 + 16) + 2
) (
  input wire clk, input wire rst,
  input wire in_valid, output wire in_ready, input wire [RB-1:0] in_data,
  output wire out_valid, input wire out_ready, output wire [RB-1:0] out_data
);
  wire a_v, a_r, b_v, b_r;
  wire [RB-1:0] a_d, b_d;
  /* verilator lint_off PINCONNECTEMPTY */
  seg_fifo #(.W(RB), .DEPTH(1)) fin (.clk(clk), .rst(rst), .in_valid(in_valid), .in_ready(in_ready),
    .in_data(in_data), .out_valid(a_v), .out_ready(a_r), .out_data(a_d), .count_o());
  seg_absorber #(.C(C), .XB(XB), .YB(YB), .ENABLE(ENABLE)) dut (.clk(clk), .rst(rst), .in_valid(a_v),
    .in_ready(a_r), .in_data(a_d), .out_valid(b_v), .out_ready(b_r), .out_data(b_d));
  seg_fifo #(.W(RB), .DEPTH(2)) fout (.clk(clk), .rst(rst), .in_valid(b_v), .in_ready(b_r), .in_data(b_d),
    .out_valid(out_valid), .out_ready(out_ready), .out_data(out_data), .count_o());
  /* verilator lint_on PINCONNECTEMPTY */
endmodule
