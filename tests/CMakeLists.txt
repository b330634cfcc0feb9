find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/data find it through SEGSTEREO_DATA and skip when absent.
get_filename_component(SEGSTEREO_DEFAULT_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(SEGSTEREO_TEST_DATA "${SEGSTEREO_DEFAULT_DATA}" CACHE PATH "Stereo data root for tests")

function(segstereo_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE segstereo::segstereo GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp ${PROJECT_SOURCE_DIR}/segstereo/src)
  target_compile_options(${name} PRIVATE ${SEGSTEREO_WARNINGS})
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "SEGSTEREO_DATA=${SEGSTEREO_TEST_DATA}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

segstereo_add_test(test_image cpp/test_image.cpp)
segstereo_add_test(test_plane_fit cpp/test_plane_fit.cpp)
segstereo_add_test(test_segment_matcher cpp/test_segment_matcher.cpp)
segstereo_add_test(test_segment_graph cpp/test_segment_graph.cpp)
segstereo_add_test(test_rasterizer cpp/test_rasterizer.cpp)
segstereo_add_test(test_refiner cpp/test_refiner.cpp)
segstereo_add_test(test_scanline_matcher cpp/test_scanline_matcher.cpp)
segstereo_add_test(test_segment_groups cpp/test_segment_groups.cpp)
segstereo_add_test(test_segment_planes cpp/test_segment_planes.cpp)
segstereo_add_test(test_plane_selector cpp/test_plane_selector.cpp)
segstereo_add_test(test_parallel cpp/test_parallel.cpp)
segstereo_add_test(test_mapped_array cpp/test_mapped_array.cpp)
segstereo_add_test(test_page_allocator cpp/test_page_allocator.cpp)
segstereo_add_test(test_census cpp/test_census.cpp)
segstereo_add_test(test_stereo_matcher cpp/test_stereo_matcher.cpp)

# Install + find_package(segstereo) from a downstream project.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -P ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
segstereo_add_test(test_line_filter cpp/test_line_filter.cpp)
segstereo_add_test(test_segmenter cpp/test_segmenter.cpp)
# The segmenter tests read real PNGs with OpenCV directly (segstereo's I/O module is separate).
target_link_libraries(test_segmenter PRIVATE ${OpenCV_LIBS})
target_include_directories(test_segmenter SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
segstereo_add_test(test_io cpp/test_io.cpp)
segstereo_add_test(test_calib cpp/test_calib.cpp)
segstereo_add_test(test_evaluate cpp/test_evaluate.cpp)
segstereo_add_test(test_sgbm cpp/test_sgbm.cpp)
# test_sgbm checks that the OpenCV thread count is restored.
target_link_libraries(test_sgbm PRIVATE ${OpenCV_LIBS})
target_include_directories(test_sgbm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
segstereo_add_test(test_synth cpp/test_synth.cpp)
segstereo_add_test(test_resize cpp/test_resize.cpp)

# The hardware model (hdl_model/, issue 5).
if(TARGET segstereo_hdl)
  foreach(_t test_hw_stream test_hw_timing test_hw_memory test_hw_options)
    segstereo_add_test(${_t} cpp/${_t}.cpp)
    target_link_libraries(${_t} PRIVATE segstereo_hdl)
  endforeach()
endif()
