find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/data skip (GTEST_SKIP / exit code 77) when it is absent.
add_subdirectory(Core)
add_subdirectory(Format)
add_subdirectory(CLI)
add_subdirectory(Benchmarks)
add_subdirectory(Connectivity)
# The VTK modules and the ParaView plugin.
add_subdirectory(Cxx)
add_subdirectory(Python)
