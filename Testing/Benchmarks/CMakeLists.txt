# Benchmarks print figures; they are commands, not tests.
add_executable(twc_bench twc_bench.cxx)
target_link_libraries(twc_bench PRIVATE twc_format twc_vtkio)
