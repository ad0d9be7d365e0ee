# Command-line round trips and bad input, driven by cli_test.py (exit 77 = skipped).
set(_twc_cli_cases wave beam step levels errors conventions gltf cow horse dance segments fields pieces)
foreach(_case IN LISTS _twc_cli_cases)
  add_test(NAME twc_cli_${_case}
    COMMAND "${TWC_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py" ${_case}
      --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}"
      --shared "${TWC_SHARED_DATA_DIR}"
      --work "${CMAKE_CURRENT_BINARY_DIR}/work")
  set_tests_properties(twc_cli_${_case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

# Faults and hostile input (issue 13): full disk (a tmpfs in a private mount
# namespace: root only, else skipped), interruption, memory budget, folders,
# repeated times, coordinates the transform cannot carry, outliers.
set(_twc_fault_cases full_disk interrupt folders memory times coordinates)
foreach(_case IN LISTS _twc_fault_cases)
  add_test(NAME twc_faults_${_case}
    COMMAND "${TWC_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/faults_test.py" ${_case}
      --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}"
      --work "${CMAKE_CURRENT_BINARY_DIR}/faults")
  set_tests_properties(twc_faults_${_case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
