#!/usr/bin/env bash
# Synthesises the front end with Yosys for a Xilinx 7-series part and prints
# the cell statistics (LUTs, flip-flops, carry chains, DSPs, block and
# distributed RAM). Every output of seg_front_end is a port, so nothing is
# optimised away.
#
#   hdl_model/rtl/synth.sh [P] [IC] [COLOUR] [ABSORB] [D_IN] [top]   # defaults: 1 3 1 1 512 seg_front_end
set -euo pipefail
cd "$(dirname "$0")"
P=${1:-1}; IC=${2:-3}; COLOUR=${3:-1}; ABSORB=${4:-1}; D_IN=${5:-512}; TOP=${6:-seg_front_end}
PARAMS="-set P $P -set IC $IC -set COLOUR $COLOUR -set ABSORB $ABSORB -set D_IN $D_IN"
if [ "$TOP" = seg_run_detector ]; then C=$([ "$IC" = 3 ] && [ "$COLOUR" = 1 ] && echo 3 || echo 1); PARAMS="-set P $P -set C $C"; fi
if [ "$TOP" = seg_absorber ]; then C=$([ "$IC" = 3 ] && [ "$COLOUR" = 1 ] && echo 3 || echo 1); PARAMS="-set C $C -set ENABLE $ABSORB"; fi
yosys -q -p "read_verilog seg_fifo.v seg_reduce.v seg_run_detector.v seg_absorber.v seg_front_end.v; \
  chparam $PARAMS $TOP; synth_xilinx -family xc7 -top $TOP; tee -o /dev/stdout stat"
