# Tests and benchmark of the connectivity coders (Touma-Gotsman valence coder,
# general cell coder) and of the CGAL mesh check.
#
# The coders are in twc_format (IO/Format), the mesh check in twc_meshcheck
# (Filters/Core).

# Cells of the shared data (read in place) and synthetic meshes, for the
# tests and the benchmark.
find_package(VTK REQUIRED COMPONENTS IOHDF)
add_library(twc_connectivity_data STATIC twcConnectivityData.cxx)
target_include_directories(twc_connectivity_data PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# PUBLIC: the link options VTK gives executables (Python symbols) must reach them.
target_link_libraries(twc_connectivity_data PUBLIC twc_core twc_vtkio VTK::IOHDF PRIVATE ZLIB::ZLIB)

# twc_connectivity_bench [DATA_DIR]: the figures of docs/CONNECTIVITY.md.
add_executable(twc_connectivity_bench twc_connectivity_bench.cxx)
target_link_libraries(twc_connectivity_bench PRIVATE twc_meshcheck twc_connectivity_data zstd::libzstd_shared)
target_compile_definitions(twc_connectivity_bench PRIVATE "TWC_SHARED_DATA_DIR=\"${TWC_SHARED_DATA_DIR}\"")

add_executable(twc_connectivity_tests TestConnectivity.cxx TestMeshCheck.cxx)
target_link_libraries(twc_connectivity_tests PRIVATE twc_meshcheck twc_connectivity_data GTest::gtest_main)
target_compile_definitions(twc_connectivity_tests PRIVATE "TWC_SHARED_DATA_DIR=\"${TWC_SHARED_DATA_DIR}\"")
target_compile_options(twc_connectivity_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
gtest_discover_tests(twc_connectivity_tests TEST_PREFIX "twc_connectivity." DISCOVERY_TIMEOUT 60)
