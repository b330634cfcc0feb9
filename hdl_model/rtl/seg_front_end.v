// The segmenter's front end, one view: pixel input FIFO -> channel reduction
// -> beat FIFO -> run detector -> raw run FIFO -> transition absorber -> run
// FIFO -> runs out (to the linker). The chain and the FIFO depths are the
// model's (hdl_model/src/simulator.cpp, ViewPipeline) with smoothing 0 and
// 8-bit samples; cycle for cycle it matches the C++ model (bench/). Every
// output is on a port, so synthesis keeps the whole datapath.
module seg_front_end #(
  parameter P = 1,          // pixels per clock
  parameter IC = 3,         // input channels (1 or 3)
  parameter COLOUR = 1,     // keep the 3 channels (else grey)
  parameter ABSORB = 1,     // transition absorption
  parameter XB = 12,        // bits of x (the width must fit)
  parameter YB = 12,        // bits of y
  parameter CB = 4,         // bits of the beat's count field
  parameter D_IN = 512,     // input FIFO depth (beats)
  parameter D_BEAT = 2,     // beat FIFO
  parameter D_RAW = 16,     // raw run FIFO
  parameter D_RUN = 64,     // run FIFO
  parameter C = (IC == 3 && COLOUR != 0) ? 3 : 1,
  parameter SB = XB + 8,
  parameter QB = XB + 16,
  parameter RB = YB + 2 * XB + C * (SB + QB + 16) + 2,
  parameter IW = P * IC * 8 + CB + 2,
  parameter WW = P * C * 8 + CB + 2
) (
  input  wire          clk,
  input  wire          rst,
  input  wire [15:0]   t_run,
  input  wire [15:0]   t_step,
  input  wire          in_valid,
  output wire          in_ready,
  input  wire [IW-1:0] in_data,
  output wire          out_valid,
  input  wire          out_ready,
  output wire [RB-1:0] out_data,
  output wire [31:0]   in_count,
  output wire [31:0]   beat_count,
  output wire [31:0]   raw_count,
  output wire [31:0]   run_count
);
  wire f0_v, f0_r, r_v, r_r, f1_v, f1_r, d_v, d_r, f2_v, f2_r, a_v, a_r;
  wire [IW-1:0] f0_d;
  wire [WW-1:0] r_d, f1_d;
  wire [RB-1:0] d_d, f2_d, a_d;

  seg_fifo #(.W(IW), .DEPTH(D_IN)) in_fifo (
    .clk(clk), .rst(rst), .in_valid(in_valid), .in_ready(in_ready), .in_data(in_data),
    .out_valid(f0_v), .out_ready(f0_r), .out_data(f0_d), .count_o(in_count));
  seg_reduce #(.P(P), .IC(IC), .COLOUR(COLOUR), .CB(CB)) reduce (
    .in_valid(f0_v), .in_ready(f0_r), .in_data(f0_d), .out_valid(r_v), .out_ready(r_r), .out_data(r_d));
  seg_fifo #(.W(WW), .DEPTH(D_BEAT)) beat_fifo (
    .clk(clk), .rst(rst), .in_valid(r_v), .in_ready(r_r), .in_data(r_d),
    .out_valid(f1_v), .out_ready(f1_r), .out_data(f1_d), .count_o(beat_count));
  seg_run_detector #(.P(P), .C(C), .XB(XB), .YB(YB), .CB(CB)) detector (
    .clk(clk), .rst(rst), .t_run(t_run), .t_step(t_step),
    .in_valid(f1_v), .in_ready(f1_r), .in_data(f1_d), .out_valid(d_v), .out_ready(d_r), .out_data(d_d));
  seg_fifo #(.W(RB), .DEPTH(D_RAW)) raw_fifo (
    .clk(clk), .rst(rst), .in_valid(d_v), .in_ready(d_r), .in_data(d_d),
    .out_valid(f2_v), .out_ready(f2_r), .out_data(f2_d), .count_o(raw_count));
  seg_absorber #(.C(C), .XB(XB), .YB(YB), .ENABLE(ABSORB)) absorber (
    .clk(clk), .rst(rst), .in_valid(f2_v), .in_ready(f2_r), .in_data(f2_d),
    .out_valid(a_v), .out_ready(a_r), .out_data(a_d));
  seg_fifo #(.W(RB), .DEPTH(D_RUN)) run_fifo (
    .clk(clk), .rst(rst), .in_valid(a_v), .in_ready(a_r), .in_data(a_d),
    .out_valid(out_valid), .out_ready(out_ready), .out_data(out_data), .count_o(run_count));
endmodule
