# Benchmarks print figures; they are commands, not tests.
add_executable(twc_bench twc_bench.cxx)
target_link_libraries(twc_bench PRIVATE twc_format twc_vtkio)
# The benchmark runs end to end on the built-in example (its figures are not
# asserted; that it decodes every band again, in the file's coding order, is).
add_test(NAME twc_bench_runs
  COMMAND twc_bench "${TWC_EXAMPLES_DIR}/wave.pvd" --rate 2 --repeat 1)
