// The segmenter's back end, one view: run linking against the previous row's
// run table, the union-find label table with its descriptor accumulators and
// free list, the end-of-row closer, the closed-segment FIFO and the descriptor
// writer. The RTL of RunLinker, LabelTable, SegmentCloser and
// DescriptorWriter (hdl_model/include/segstereo/hdl/) with
// overlap_end_of_row = false (two run-table banks: the linker waits for the
// end-of-row job) and merge_cycles = MC >= 1; cycle for cycle it matches the
// C++ model (bench/bench_seg_back_end.cpp).
//
// Linker, per run (cost max(1, pairs) + hops + merges * MC clocks, the first
// one the clock the run is taken): each clock evaluates one overlapping pair
// of the previous row (the link test |S_r n_q - S_q n_r| <= T n_r n_q, every
// channel), or follows one parent link, or spends a merge clock; the clock
// that completes the last item also attaches the run to its root (or takes a
// label from the free list) and writes it to the current bank.
// Closer, per row (a job the clock after the row is linked): resolve the
// row's labels to roots, scan the previous row's runs and close roots not
// continued (the descriptor goes into the FIFO in the step's last clock; the
// scan waits while it is full), free the labels merged in the row; one step
// per clock plus one per parent link. After the frame's last row a final job
// closes what is left. Tables are register arrays read asynchronously (the
// cycle-exact mirror of the model, not an optimised memory organisation).
//
// Run records in: as seg_run_detector's. Descriptors out (LSB first): id, y0,
// y1, x_min, x_max, area, C sums, C sums of squares, sum x, sum y, run count,
// small; wr_valid pulses when the writer takes one.
module seg_back_end #(
  parameter C = 3,
  parameter XB = 12,
  parameter YB = 12,
  parameter SLOTS = 256,        // label table depth
  parameter LB = 8,             // label bits (SLOTS <= 2^LB)
  parameter RUNS = 256,         // run-table depth (runs per row)
  parameter RNB = 9,            // bits of a run index (holds RUNS)
  parameter AB = 20,            // area, run count, stamps and ids
  parameter MC = 1,             // merge_cycles (>= 1)
  parameter D_SEG = 64,         // closed-segment FIFO depth
  parameter DB = 1,             // writer clocks per descriptor
  parameter SB = XB + 8,
  parameter QB = XB + 16,
  parameter RB = YB + 2 * XB + C * (SB + QB + 16) + 2,
  parameter SSB = AB + 8,       // a segment's sum
  parameter SQB = AB + 16,      // a segment's sum of squares
  parameter SXB = AB + XB,      // sum of x
  parameter SYB = AB + YB,      // sum of y
  parameter DW = AB + 2 * YB + 2 * XB + AB + C * (SSB + SQB) + SXB + SYB + AB + 1
) (
  input  wire          clk,
  input  wire          rst,
  input  wire [15:0]   t_link,
  input  wire [AB-1:0] min_area,
  input  wire          in_valid,
  output wire          in_ready,
  input  wire [RB-1:0] in_data,
  output wire          wr_valid,
  output wire [DW-1:0] wr_data,
  output wire [31:0]   seg_count,   // closed-segment FIFO entries
  output wire [31:0]   rows_done,   // end-of-row jobs done
  output wire          error        // a run needed more than two pointer skips (cannot happen with tiled rows)
);
  localparam OX0 = YB, OX1 = YB + XB, OS = YB + 2 * XB, OLR = OS + C * (SB + QB + 16), OLF = OLR + 1;
  localparam PW = 2 * (XB + 8 + XB) + 24;  // width of the link test's products
  localparam [31:0] MC32 = MC, DB32 = DB - 1;
  localparam [7:0] MC8 = MC32[7:0], DB8 = DB32[7:0];

  // ---------------------------------------------------------------- tables
  // label table: union-find part and accumulators
  reg [LB-1:0] parent [0:SLOTS-1];
  reg [AB-1:0] stamp [0:SLOTS-1];
  reg alive [0:SLOTS-1];
  reg [YB-1:0] y0a [0:SLOTS-1], lrow [0:SLOTS-1];
  reg [XB-1:0] xmin [0:SLOTS-1], xmax [0:SLOTS-1];
  reg [AB-1:0] area [0:SLOTS-1], rcnt [0:SLOTS-1];
  reg [SXB-1:0] sumx [0:SLOTS-1];
  reg [SYB-1:0] sumy [0:SLOTS-1];
  reg [C*SSB-1:0] asum [0:SLOTS-1];
  reg [C*SQB-1:0] asq [0:SLOTS-1];
  // free list (a stack) and the never-used counter
  reg [LB-1:0] fstack [0:SLOTS-1];
  reg [LB:0] sp, never;
  // two run-table banks, entry = bank * RUNS + index
  reg [XB-1:0] bx0 [0:2*RUNS-1], bx1 [0:2*RUNS-1];
  reg [C*SB-1:0] bsum [0:2*RUNS-1];
  reg [LB-1:0] blab [0:2*RUNS-1];
  reg [RNB-1:0] bcount [0:1];
  reg cb;  // the current bank; the previous is ~cb
  // labels merged in the row being linked
  reg [LB-1:0] mlist [0:RUNS-1];
  reg [RNB-1:0] mcount;
  reg [AB-1:0] next_stamp, next_id;

  // ---------------------------------------------------------------- linker state
  reg l_busy;
  reg [RB-1:0] r_reg;
  reg [RNB-1:0] k_reg, j;          // the pair being evaluated; the row's previous-row pointer
  reg [1:0] item_reg;              // 0 pair, 1 hop, 2 merge clocks
  reg [LB-1:0] node_reg, root_reg;
  reg root_valid_reg;
  reg [7:0] mleft_reg;
  reg [YB:0] linking_row;          // row being linked (YB+1 bits: "none" = all ones)
  reg [YB:0] rows_linked;
  reg frame_linked;                // the frame's last row is linked
  reg [YB:0] last_row_y;

  // ---------------------------------------------------------------- closer state
  reg c_active, c_final, c_done_frame;
  reg [1:0] c_phase;               // 0 resolve, 1 scan, 2 free
  reg [RNB-1:0] c_i;
  reg [LB-1:0] c_node;
  reg c_walking;
  reg [YB:0] jobs_started, jobs_done, c_row;

  // ---------------------------------------------------------------- descriptor FIFO and writer
  wire f_in_ready, f_out_valid;
  wire [DW-1:0] f_out_data;
  reg [7:0] w_busy;
  wire w_take = f_out_valid && w_busy == 0;
  assign wr_valid = w_take;
  assign wr_data = f_out_data;
  reg c_push;
  reg [DW-1:0] c_desc;
  seg_fifo #(.W(DW), .DEPTH(D_SEG)) seg_fifo_i (
    .clk(clk), .rst(rst), .in_valid(c_push), .in_ready(f_in_ready), .in_data(c_desc),
    .out_valid(f_out_valid), .out_ready(w_take), .out_data(f_out_data), .count_o(seg_count));
  assign rows_done = {{(31 - YB){1'b0}}, jobs_done};

  // ---------------------------------------------------------------- helpers
  function [LB-1:0] older;  // the survivor of a merge
    input [LB-1:0] a, b;
    begin
      older = stamp[a] < stamp[b] ? a : b;
    end
  endfunction

  // ================================================================ linker (combinational)
  wire [RB-1:0] r = l_busy ? r_reg : in_data;
  wire [YB-1:0] r_y = r[0 +: YB];
  wire [XB-1:0] r_x0 = r[OX0 +: XB], r_x1 = r[OX1 +: XB];
  wire [XB-1:0] r_n = r_x1 - r_x0;
  wire new_row = {1'b0, in_data[0 +: YB]} != linking_row;
  // Without the third bank a row waits for the previous row's job (seen through a register).
  wire hazard_ok = !new_row || in_data[0 +: YB] == 0 || jobs_done >= {1'b0, in_data[0 +: YB]};
  assign in_ready = !l_busy && hazard_ok;
  wire take = in_valid && in_ready;
  wire pbank = ~cb;
  wire [RNB-1:0] pm = bcount[pbank];
  // The previous-row pointer: the row's first run starts at 0; a run skips
  // previous runs that end before it (at most two: j stays on the last pair visited).
  wire [RNB-1:0] j_base = new_row ? {RNB{1'b0}} : j;
  reg [RNB-1:0] k_start;
  reg skip_overflow;  // more than two skips: a bench error
  always @* begin
    k_start = j_base;
    skip_overflow = 1'b0;
    if (k_start < pm && bx1[{pbank, k_start[RNB-2:0]}] <= r_x0) k_start = k_start + 1;
    if (k_start < pm && bx1[{pbank, k_start[RNB-2:0]}] <= r_x0) k_start = k_start + 1;
    if (k_start < pm && bx1[{pbank, k_start[RNB-2:0]}] <= r_x0) skip_overflow = 1'b1;
  end
  wire [RNB-1:0] k = l_busy ? k_reg : k_start;
  wire [1:0] item = l_busy ? item_reg : 2'd0;
  wire pair_exists_at_k = k < pm && bx0[{pbank, k[RNB-2:0]}] < r_x1;
  wire [RNB-1:0] k1 = k + 1;
  wire pair_exists_next = k1 < pm && bx0[{pbank, k1[RNB-2:0]}] < r_x1;
  wire [LB-1:0] root_c = l_busy ? root_reg : {LB{1'b0}};
  wire root_valid_c = l_busy ? root_valid_reg : 1'b0;

  // the link test of pair k
  reg link_ok;
  reg signed [PW-1:0] lhs, rhs, dd, lim;
  reg [XB-1:0] nq;
  integer ch;
  always @* begin
    nq = bx1[{pbank, k[RNB-2:0]}] - bx0[{pbank, k[RNB-2:0]}];
    lim = $signed({{(PW - 16){1'b0}}, t_link}) * $signed({{(PW - XB){1'b0}}, r_n}) *
          $signed({{(PW - XB){1'b0}}, nq});
    link_ok = 1'b1;
    lhs = 0;
    rhs = 0;
    dd = 0;
    for (ch = 0; ch < C; ch = ch + 1) begin
      lhs = $signed({{(PW - SB){1'b0}}, r[OS + ch * SB +: SB]}) * $signed({{(PW - XB){1'b0}}, nq});
      rhs = $signed({{(PW - SB){1'b0}}, bsum[{pbank, k[RNB-2:0]}][ch * SB +: SB]}) *
            $signed({{(PW - XB){1'b0}}, r_n});
      dd = lhs - rhs;
      if (dd > lim || -dd > lim) link_ok = 1'b0;
    end
  end

  // What this clock does: an item finishes with a root found (found), or
  // continues (next item), and the run may finish.
  reg found;
  reg [LB-1:0] found_root;
  reg [1:0] n_item;
  reg [LB-1:0] n_node;
  reg [RNB-1:0] n_k;
  reg n_more;          // another clock follows for this run
  reg do_merge;
  reg [7:0] n_mleft;
  always @* begin
    found = 1'b0;
    found_root = 0;
    n_item = 2'd0;
    n_node = node_reg;
    n_k = k;
    n_more = 1'b0;
    do_merge = 1'b0;
    n_mleft = mleft_reg;
    case (item)
      2'd0: begin  // pair k (or no pair at all)
        if (pair_exists_at_k && link_ok) begin
          if (parent[blab[{pbank, k[RNB-2:0]}]] == blab[{pbank, k[RNB-2:0]}]) begin
            found = 1'b1;
            found_root = blab[{pbank, k[RNB-2:0]}];
          end else begin
            n_item = 2'd1;
            n_node = parent[blab[{pbank, k[RNB-2:0]}]];
            n_more = 1'b1;
          end
        end else if (pair_exists_at_k && pair_exists_next) begin
          n_k = k1;
          n_more = 1'b1;
        end
      end
      2'd1: begin  // one parent link
        if (parent[node_reg] == node_reg) begin
          found = 1'b1;
          found_root = node_reg;
        end else begin
          n_item = 2'd1;
          n_node = parent[node_reg];
          n_more = 1'b1;
        end
      end
      default: begin  // merge clocks
        if (mleft_reg > 1) begin
          n_item = 2'd2;
          n_mleft = mleft_reg - 1;
          n_more = 1'b1;
        end else if (pair_exists_next) begin
          n_k = k1;
          n_more = 1'b1;
        end
      end
    endcase
    if (found) begin
      if (root_valid_c && found_root != root_c) begin
        do_merge = 1'b1;
        n_item = 2'd2;
        n_mleft = MC8;
        n_more = 1'b1;
      end else if (pair_exists_next) begin
        n_k = k1;
        n_more = 1'b1;
      end
    end
  end
  wire active_now = l_busy || take;
  wire finish = active_now && !n_more;
  wire [LB-1:0] merge_keep = older(root_c, found_root);
  wire [LB-1:0] merge_gone = merge_keep == root_c ? found_root : root_c;
  wire [LB-1:0] root_after = do_merge ? merge_keep : (found && !root_valid_c ? found_root : root_c);
  wire root_valid_after = root_valid_c || found;
  wire [LB-1:0] sp_top = sp[LB-1:0] - 1'b1;  // the stack's top entry (sp > 0)
  wire [LB-1:0] new_slot = sp != 0 ? fstack[sp_top] : never[LB-1:0];

  // ================================================================ closer (combinational)
  wire c_start_row = !c_active && !c_done_frame && rows_linked > jobs_started;
  wire c_start_final = !c_active && !c_done_frame && frame_linked && jobs_started == last_row_y + 1 &&
                       jobs_done == jobs_started && !c_final;
  wire c_start = c_start_row || c_start_final;
  wire c_now = c_active || c_start;
  wire [1:0] c_ph = c_active ? c_phase : (c_start_final ? 2'd1 : 2'd0);
  wire [RNB-1:0] c_idx = c_active ? c_i : {RNB{1'b0}};
  wire c_fin = c_active ? c_final : c_start_final;
  wire [YB:0] c_y = c_active ? c_row : jobs_started;   // the job's row
  wire cbank_cur = cb, cbank_prev = ~cb;
  wire [RNB-1:0] c_cnt_ph = c_ph == 2'd0 ? bcount[cbank_cur] : (c_ph == 2'd1 ? bcount[cbank_prev] : mcount);
  wire [LB-1:0] c_lab = c_ph == 2'd0 ? blab[{cbank_cur, c_idx[RNB-2:0]}] : blab[{cbank_prev, c_idx[RNB-2:0]}];
  wire [LB-1:0] c_cur_node = (c_active && c_walking) ? c_node : c_lab;
  wire c_at_root = parent[c_cur_node] == c_cur_node;
  // A phase with no steps is skipped without a clock; the resolve phase always has one.
  wire c_closes = c_ph == 2'd1 && c_at_root && alive[c_cur_node] &&
                  (c_fin || {1'b0, lrow[c_cur_node]} + 1 == c_y);
  wire c_step_in_phase = c_idx < c_cnt_ph;
  wire c_stall = c_now && c_step_in_phase && c_ph != 2'd2 && c_closes && !f_in_ready;
  reg [DW-1:0] desc;
  always @* begin
    desc = {area[c_cur_node] < min_area, rcnt[c_cur_node], sumy[c_cur_node], sumx[c_cur_node], asq[c_cur_node],
            asum[c_cur_node], area[c_cur_node], xmax[c_cur_node], xmin[c_cur_node], lrow[c_cur_node],
            y0a[c_cur_node], next_id};
    c_push = c_now && c_step_in_phase && c_ph == 2'd1 && c_closes && f_in_ready;
    c_desc = desc;
  end

  // ================================================================ state updates
  integer q;
  reg [RNB-1:0] c_i_next;
  reg [1:0] c_ph_next;
  reg c_job_end;
  reg [RNB:0] nb_cur, nb_prev, nm;
  always @* begin
    // the closer's next step (and whether the job ends with this clock)
    c_i_next = c_idx;
    c_ph_next = c_ph;
    c_job_end = 1'b0;
    nb_cur = {1'b0, bcount[cbank_cur]};
    nb_prev = {1'b0, bcount[cbank_prev]};
    nm = {1'b0, mcount};
    if (c_now && !c_stall) begin
      if (c_ph == 2'd2 || c_at_root) begin
        c_i_next = c_idx + 1;
        // move to the next phase that has steps
        if ({1'b0, c_i_next} >= (c_ph == 2'd0 ? nb_cur : (c_ph == 2'd1 ? nb_prev : nm))) begin
          c_i_next = 0;
          if (c_fin) c_job_end = 1'b1;
          else if (c_ph == 2'd0) begin
            if (nb_prev != 0) c_ph_next = 2'd1;
            else if (nm != 0) c_ph_next = 2'd2;
            else c_job_end = 1'b1;
          end else if (c_ph == 2'd1) begin
            if (nm != 0) c_ph_next = 2'd2;
            else c_job_end = 1'b1;
          end else begin
            c_job_end = 1'b1;
          end
        end
      end
    end
  end

  always @(posedge clk) begin
    if (rst) begin
      sp <= 0;
      never <= 0;
      cb <= 1'b0;
      bcount[0] <= 0;
      bcount[1] <= 0;
      mcount <= 0;
      next_stamp <= 0;
      next_id <= 0;
      l_busy <= 1'b0;
      item_reg <= 0;
      root_valid_reg <= 1'b0;
      linking_row <= {(YB + 1){1'b1}};
      rows_linked <= 0;
      frame_linked <= 1'b0;
      last_row_y <= 0;
      j <= 0;
      c_active <= 1'b0;
      c_final <= 1'b0;
      c_done_frame <= 1'b0;
      c_phase <= 0;
      c_i <= 0;
      c_walking <= 1'b0;
      jobs_started <= 0;
      jobs_done <= 0;
      c_row <= 0;
      w_busy <= 0;
    end else begin
      // ---- writer
      if (w_take) w_busy <= DB8;
      else if (w_busy != 0) w_busy <= w_busy - 1;
      // ---- linker
      if (take) begin
        r_reg <= in_data;
        if (new_row) begin
          linking_row <= {1'b0, in_data[0 +: YB]};
        end
      end
      if (active_now) begin
        if (do_merge) begin
          // the gone label's accumulators join the survivor's; it points at the survivor
          area[merge_keep] <= area[merge_keep] + area[merge_gone];
          sumx[merge_keep] <= sumx[merge_keep] + sumx[merge_gone];
          sumy[merge_keep] <= sumy[merge_keep] + sumy[merge_gone];
          for (q = 0; q < C; q = q + 1) begin
            asum[merge_keep][q * SSB +: SSB] <= asum[merge_keep][q * SSB +: SSB] + asum[merge_gone][q * SSB +: SSB];
            asq[merge_keep][q * SQB +: SQB] <= asq[merge_keep][q * SQB +: SQB] + asq[merge_gone][q * SQB +: SQB];
          end
          xmin[merge_keep] <= xmin[merge_keep] < xmin[merge_gone] ? xmin[merge_keep] : xmin[merge_gone];
          xmax[merge_keep] <= xmax[merge_keep] > xmax[merge_gone] ? xmax[merge_keep] : xmax[merge_gone];
          rcnt[merge_keep] <= rcnt[merge_keep] + rcnt[merge_gone];
          y0a[merge_keep] <= y0a[merge_keep] < y0a[merge_gone] ? y0a[merge_keep] : y0a[merge_gone];
          lrow[merge_keep] <= lrow[merge_keep] > lrow[merge_gone] ? lrow[merge_keep] : lrow[merge_gone];
          parent[merge_gone] <= merge_keep;
          mlist[mcount[RNB-2:0]] <= merge_gone;
          mcount <= mcount + 1;
        end
        if (finish) begin
          // attach the run to its root, or start a segment with a free label
          if (!root_valid_after) begin
            parent[new_slot] <= new_slot;
            stamp[new_slot] <= next_stamp;
            next_stamp <= next_stamp + 1;
            alive[new_slot] <= 1'b1;
            y0a[new_slot] <= r_y;
            lrow[new_slot] <= r_y;
            xmin[new_slot] <= r_x0;
            xmax[new_slot] <= r_x1 - 1;
            rcnt[new_slot] <= 1;
            area[new_slot] <= {{(AB - XB){1'b0}}, r_n};
            sumx[new_slot] <= ({{(SXB - XB){1'b0}}, r_n} * ({{(SXB - XB){1'b0}}, r_x0} + {{(SXB - XB){1'b0}}, r_x1} - 1)) >> 1;
            sumy[new_slot] <= {{(SYB - XB){1'b0}}, r_n} * {{(SYB - YB){1'b0}}, r_y};
            for (q = 0; q < C; q = q + 1) begin
              asum[new_slot][q * SSB +: SSB] <= {{(SSB - SB){1'b0}}, r[OS + q * SB +: SB]};
              asq[new_slot][q * SQB +: SQB] <= {{(SQB - QB){1'b0}}, r[OS + C * SB + q * QB +: QB]};
            end
            if (sp != 0) sp <= sp - 1;
            else never <= never + 1;
          end else begin
            lrow[root_after] <= r_y;
            area[root_after] <= area[root_after] + {{(AB - XB){1'b0}}, r_n};
            sumx[root_after] <= sumx[root_after] +
                ((({{(SXB - XB){1'b0}}, r_n}) * ({{(SXB - XB){1'b0}}, r_x0} + {{(SXB - XB){1'b0}}, r_x1} - 1)) >> 1);
            sumy[root_after] <= sumy[root_after] + {{(SYB - XB){1'b0}}, r_n} * {{(SYB - YB){1'b0}}, r_y};
            for (q = 0; q < C; q = q + 1) begin
              asum[root_after][q * SSB +: SSB] <= asum[root_after][q * SSB +: SSB] +
                                                  {{(SSB - SB){1'b0}}, r[OS + q * SB +: SB]};
              asq[root_after][q * SQB +: SQB] <= asq[root_after][q * SQB +: SQB] +
                                                 {{(SQB - QB){1'b0}}, r[OS + C * SB + q * QB +: QB]};
            end
            xmin[root_after] <= xmin[root_after] < r_x0 ? xmin[root_after] : r_x0;
            xmax[root_after] <= xmax[root_after] > r_x1 - 1 ? xmax[root_after] : r_x1 - 1;
            rcnt[root_after] <= rcnt[root_after] + 1;
          end
          bx0[{cb, bcount[cb][RNB-2:0]}] <= r_x0;
          bx1[{cb, bcount[cb][RNB-2:0]}] <= r_x1;
          for (q = 0; q < C; q = q + 1) bsum[{cb, bcount[cb][RNB-2:0]}][q * SB +: SB] <= r[OS + q * SB +: SB];
          blab[{cb, bcount[cb][RNB-2:0]}] <= root_valid_after ? root_after : new_slot;
          bcount[cb] <= bcount[cb] + 1;
          j <= k;
          if (r[OLR]) begin
            rows_linked <= {1'b0, r_y} + 1;
            j <= 0;
            if (r[OLF]) begin
              frame_linked <= 1'b1;
              last_row_y <= {1'b0, r_y};
            end
          end
          l_busy <= 1'b0;
          root_valid_reg <= 1'b0;
          item_reg <= 0;
        end else begin
          l_busy <= 1'b1;
          k_reg <= n_k;
          item_reg <= n_item;
          node_reg <= n_node;
          mleft_reg <= n_mleft;
          root_reg <= root_after;
          root_valid_reg <= root_valid_after;
        end
      end
      // ---- closer
      if (c_start) begin
        jobs_started <= jobs_started + (c_start_row ? 1 : 0);
        c_row <= jobs_started;
        c_final <= c_start_final;
      end
      if (c_now && !c_stall) begin
        if (c_ph == 2'd0 && c_at_root && c_step_in_phase)
          blab[{cbank_cur, c_idx[RNB-2:0]}] <= c_cur_node;  // resolved to the root
        if (c_ph == 2'd1 && c_at_root && c_closes) begin
          alive[c_cur_node] <= 1'b0;
          fstack[sp[LB-1:0]] <= c_cur_node;
          sp <= sp + 1;
          next_id <= next_id + 1;
        end
        if (c_ph == 2'd2) begin
          alive[mlist[c_idx[RNB-2:0]]] <= 1'b0;
          fstack[sp[LB-1:0]] <= mlist[c_idx[RNB-2:0]];
          sp <= sp + 1;
        end
        c_walking <= c_ph != 2'd2 && !c_at_root;
        c_node <= parent[c_cur_node];
        c_i <= c_i_next;
        c_phase <= c_ph_next;
        c_active <= !c_job_end;
        if (c_job_end) begin
          c_walking <= 1'b0;
          c_phase <= 0;
          if (c_fin) begin
            c_done_frame <= 1'b1;
          end else begin
            jobs_done <= jobs_done + 1;
            // the current bank becomes the previous one; merged labels are gone
            cb <= ~cb;
            bcount[~cb] <= 0;
            mcount <= 0;
          end
        end
      end else if (c_start) begin
        c_active <= 1'b1;
        c_phase <= c_ph;
        c_i <= c_idx;
      end
    end
  end

  assign error = take && skip_overflow;
endmodule
