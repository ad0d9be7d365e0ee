# VTK pipeline tests of the modules TWC::Filters and TWC::IO with a mock
# temporal source that counts the steps it is asked for (TestTemporalPipeline.cxx).
add_executable(twc_vtk_tests TestTemporalPipeline.cxx)
# VTK::PythonUsed: the adapter inside the modules links ParaView's
# VTKExtensionsMisc, which needs libpython in any executable that loads it.
target_link_libraries(twc_vtk_tests PRIVATE
  TWC::Filters TWC::IO VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
  VTK::PythonUsed
  # The progress case calls twc::encode itself, to see the encoder's own
  # fractions (build-tree static libraries, as the command-line tool links).
  twc_format twc_vtkio)
target_compile_options(twc_vtk_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
file(MAKE_DIRECTORY "${_work}")
foreach(_case IN ITEMS gather roundtrip subbands quantize fanout writer errors outlier progress stream)
  add_test(NAME twc_vtk_${_case} COMMAND twc_vtk_tests ${_case} "${_work}")
  set_tests_properties(twc_vtk_${_case} PROPERTIES TIMEOUT 300)
endforeach()

# GoogleTest tests of the adapter's spatial partitioner twcVTKPartition (twc
# encode --pieces) on the generated wave example and on grids the test builds.
add_executable(twc_partition_tests TestPartition.cxx)
target_link_libraries(twc_partition_tests PRIVATE twc_vtkio VTK::PythonUsed GTest::gtest_main)
target_compile_definitions(twc_partition_tests PRIVATE "TWC_EXAMPLES_DIR=\"${TWC_EXAMPLES_DIR}\"")
target_compile_options(twc_partition_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
if(TARGET twc_examples)
  add_dependencies(twc_partition_tests twc_examples)
endif()
gtest_discover_tests(twc_partition_tests TEST_PREFIX "twc_partition." DISCOVERY_TIMEOUT 60)
