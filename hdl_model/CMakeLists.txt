# Cycle-level hardware model of the segstereo pipeline (docs/HARDWARE.md):
# one module per file, a simulator and an analytic estimate. Tests are in
# tests/cpp/test_hw_*.cpp; the Verilog of the front end and its Verilator
# benches are in rtl/ and bench/.
add_library(segstereo_hdl
  src/options.cpp
  src/presets.cpp
  src/pixel_source.cpp
  src/line_filter_stage.cpp
  src/run_detector.cpp
  src/transition_absorber.cpp
  src/label_table.cpp
  src/run_linker.cpp
  src/segment_closer.cpp
  src/descriptor_writer.cpp
  src/correspondence_engine.cpp
  src/disparity_output.cpp
  src/memory.cpp
  src/workload.cpp
  src/simulator.cpp
  src/analytic.cpp
)
add_library(segstereo::hdl ALIAS segstereo_hdl)
target_include_directories(segstereo_hdl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(segstereo_hdl PUBLIC segstereo::segstereo)
target_compile_options(segstereo_hdl PRIVATE ${SEGSTEREO_WARNINGS})
