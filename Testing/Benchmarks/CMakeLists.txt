# Benchmarks print figures; they are commands, not tests.
add_executable(twc_bench twc_bench.cxx)
target_link_libraries(twc_bench PRIVATE twc_format twc_vtkio)
# The benchmark runs end to end on the built-in example (its figures are not
# asserted; that it decodes every band again, in the file's coding order, is).
add_test(NAME twc_bench_runs
  COMMAND twc_bench "${TWC_EXAMPLES_DIR}/wave.pvd" --rate 2 --repeat 1)

# twc_peers: TWC beside zfp, meshoptimizer and Draco on one sequence, at equal
# KG error (docs/BENCHMARKS.md). Built only where all three peers are found
# (Debian: libzfp-dev libmeshoptimizer-dev libdraco-dev), so that the rest of
# the project never depends on them.
find_package(zfp CONFIG QUIET)
find_package(meshoptimizer CONFIG QUIET)
find_package(draco CONFIG QUIET)
if(zfp_FOUND AND meshoptimizer_FOUND AND draco_FOUND)
  add_executable(twc_peers twc_peers.cxx)
  target_link_libraries(twc_peers PRIVATE twc_format twc_vtkio
    zfp::zfp meshoptimizer::meshoptimizer draco::draco)
  # A short run on the built-in example: a row per codec, every figure finite.
  add_test(NAME twc_peers_runs
    COMMAND twc_peers "${TWC_EXAMPLES_DIR}/wave.pvd" --rate 2 --repeat 1 --csv --check)
else()
  set(_missing)
  foreach(_peer zfp meshoptimizer draco)
    if(NOT ${_peer}_FOUND)
      list(APPEND _missing ${_peer})
    endif()
  endforeach()
  message(STATUS "twc_peers not built: ${_missing} not found "
    "(apt-get install libzfp-dev libmeshoptimizer-dev libdraco-dev)")
  # The smoke test stays registered and skips, so that its absence shows.
  add_test(NAME twc_peers_runs COMMAND sh -c "echo 'twc_peers: peer libraries absent, skipped'; exit 77")
  set_tests_properties(twc_peers_runs PROPERTIES SKIP_RETURN_CODE 77)
endif()
