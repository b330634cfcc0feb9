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
segstereo_add_test(test_synth cpp/test_synth.cpp)
