add_executable(twc_format_tests TestFormat.cxx TestSegments.cxx TestFields.cxx TestBlocks.cxx TestPieces.cxx
  TestCollective.cxx TestGroupCoder.cxx)
target_link_libraries(twc_format_tests PRIVATE twc_format ZLIB::ZLIB zstd::libzstd_shared GTest::gtest_main)
gtest_discover_tests(twc_format_tests DISCOVERY_TIMEOUT 60)
