# SPDX-License-Identifier: BSD-3-Clause
# One CTest run of a fuzz target (cmake -P):
#   MODE=fuzz         fuzz for SECONDS from the seeds in SEEDS, copied to
#                     SCRATCH/corpus first so that the run never grows the
#                     tree's corpus; findings go to SCRATCH/artifacts;
#   MODE=regressions  run every file in SEEDS once (the reproducers of past
#                     findings); an empty or missing folder passes.
# libFuzzer exits non-zero on any finding: a sanitizer report, an uncaught
# exception, an input over 1 s (-timeout), a malloc over 2 GiB
# (-malloc_limit_mb) or a process over 2.5 GiB (-rss_limit_mb).
set(_limits -rss_limit_mb=2560 -malloc_limit_mb=2048 -timeout=1)
file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}/corpus" "${SCRATCH}/artifacts")

if(MODE STREQUAL "regressions")
  file(GLOB _inputs LIST_DIRECTORIES false "${SEEDS}/*")
  list(FILTER _inputs EXCLUDE REGEX "/README[^/]*$")
  if(NOT _inputs)
    message(STATUS "No reproducers in ${SEEDS}")
    return()
  endif()
  execute_process(COMMAND "${FUZZER}" ${_limits} "-artifact_prefix=${SCRATCH}/artifacts/" ${_inputs}
    RESULT_VARIABLE _result)
else()
  if(EXISTS "${SEEDS}")
    file(GLOB _seeds LIST_DIRECTORIES false "${SEEDS}/*")
    if(_seeds)
      file(COPY ${_seeds} DESTINATION "${SCRATCH}/corpus")
    endif()
  else()
    message(WARNING "No seeds in ${SEEDS}: fuzzing from an empty corpus")
  endif()
  execute_process(COMMAND "${FUZZER}" ${_limits} -max_total_time=${SECONDS} -print_final_stats=1
      "-artifact_prefix=${SCRATCH}/artifacts/" "${SCRATCH}/corpus"
    RESULT_VARIABLE _result)
endif()
if(NOT _result EQUAL 0)
  file(GLOB _found "${SCRATCH}/artifacts/*")
  message(FATAL_ERROR "${FUZZER} failed (${_result}); inputs: ${_found}")
endif()
