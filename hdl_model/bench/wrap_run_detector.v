// Bench wrapper: a one-entry input FIFO, the run detector, a two-entry output
// FIFO (the model's channel semantics on both sides of the module).
module wrap_run_detector #(
  parameter P = 1, parameter C = 3, parameter XB = 12, parameter YB = 12, parameter CB = 4,
  parameter RB = YB + 2 * XB + C * (XB + 8 + XB + 16 + 16) + 2, parameter BW = P * C * 8 + CB + 2
) (
  input wire clk, input wire rst, input wire [15:0] t_run, input wire [15:0] t_step,
  input wire in_valid, output wire in_ready, input wire [BW-1:0] in_data,
  output wire out_valid, input wire out_ready, output wire [RB-1:0] out_data
);
  wire a_v, a_r, b_v, b_r;
  wire [BW-1:0] a_d;
  wire [RB-1:0] b_d;
  /* verilator lint_off PINCONNECTEMPTY */
  seg_fifo #(.W(BW), .DEPTH(1)) fin (.clk(clk), .rst(rst), .in_valid(in_valid), .in_ready(in_ready),
    .in_data(in_data), .out_valid(a_v), .out_ready(a_r), .out_data(a_d), .count_o());
  seg_run_detector #(.P(P), .C(C), .XB(XB), .YB(YB), .CB(CB)) dut (.clk(clk), .rst(rst), .t_run(t_run),
    .t_step(t_step), .in_valid(a_v), .in_ready(a_r), .in_data(a_d), .out_valid(b_v), .out_ready(b_r), .out_data(b_d));
  seg_fifo #(.W(RB), .DEPTH(2)) fout (.clk(clk), .rst(rst), .in_valid(b_v), .in_ready(b_r), .in_data(b_d),
    .out_valid(out_valid), .out_ready(out_ready), .out_data(out_data), .count_o());
  /* verilator lint_on PINCONNECTEMPTY */
endmodule
