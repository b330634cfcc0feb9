# The segstereo library: one stage per file (see DEVELOPERS.md for the map).
set(SEGSTEREO_SOURCES
  src/image.cpp
  src/page_allocator.cpp
  # matcher stages (issue 4)
  src/plane_fit.cpp
  src/segment_matcher.cpp
  src/segment_graph.cpp
  src/rasterizer.cpp
  src/span_table.cpp
  src/census.cpp
  src/refiner.cpp
  src/scanline_matcher.cpp
  src/segment_planes.cpp
  src/segment_groups.cpp
  src/plane_selector.cpp
  src/plane_smoothing.cpp
  src/stereo_matcher.cpp
  src/line_filter.cpp
  src/segment_edges.cpp
  src/segmenter.cpp
  src/segmenter_reference.cpp
  src/io.cpp
  src/calib.cpp
  src/evaluate.cpp
  src/sgbm.cpp
  src/resize.cpp
  src/synth.cpp
  src/synth_layout.cpp
  src/synth_reference.cpp
  src/synth_texture.cpp
)
# Synthetic scenes are bit-identical on every machine only if no compiler
# fuses a*b+c into an FMA on some targets and not on others.
set_source_files_properties(src/synth.cpp src/synth_layout.cpp src/synth_reference.cpp src/synth_texture.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

add_library(segstereo ${SEGSTEREO_SOURCES})
add_library(segstereo::segstereo ALIAS segstereo)
target_include_directories(segstereo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(segstereo PUBLIC cxx_std_17)
target_compile_options(segstereo PRIVATE ${SEGSTEREO_WARNINGS})
if(SEGSTEREO_NATIVE)
  target_compile_options(segstereo PRIVATE -march=native)
elseif(SEGSTEREO_X86_LEVEL)
  target_compile_options(segstereo PRIVATE -march=${SEGSTEREO_X86_LEVEL})
endif()
# The instruction set is the library's own (PRIVATE), but its public structs
# hold fixed-size Eigen matrices (calibration), whose alignment Eigen raises
# to 32 or 64 bytes under AVX: a -march=native library and code built
# without it (the bindings, the tests, a user's program) would disagree on
# their layout (the KITTI calibration came back corrupted in the bindings
# of such a build). Eigen's alignment is pinned to 16 bytes for everyone.
target_compile_definitions(segstereo PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MAX_ALIGN_BYTES=16)
# OpenCV only appears in the implementation (image codecs, the SGBM baseline);
# the public headers use segstereo's own Image types.
target_link_libraries(segstereo
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE ${OpenCV_LIBS} Boost::boost)
target_include_directories(segstereo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(segstereo PROPERTIES EXPORT_NAME segstereo)

if(NOT SKBUILD)
  install(TARGETS segstereo EXPORT segstereoTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/segstereo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
