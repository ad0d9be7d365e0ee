# GoogleTest unit tests of the VTK-free core (Filters/Core): lifting transform,
# subband layout and gains, quantizer, metrics, sequence validation, GGD model
# and allocator.
add_executable(twc_core_tests
  TestAllocation.cxx
  TestLifting.cxx
  TestQuantizer.cxx
  TestBlockedExactness.cxx
  TestMetrics.cxx
  TestSequence.cxx
  TestInputCheck.cxx)
target_link_libraries(twc_core_tests PRIVATE twc_core GTest::gtest_main)
target_compile_options(twc_core_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# The prefix lets `ctest -R twc_core` pick these tests out of the whole suite.
gtest_discover_tests(twc_core_tests TEST_PREFIX "twc_core." DISCOVERY_TIMEOUT 60)
