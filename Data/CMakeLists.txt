# The project's own small animated examples (see README.md), generated at
# build time into ${CMAKE_BINARY_DIR}/Data; nothing generated is committed.
#
# Debian's numpy and VTK Python modules live in /usr/bin/python3; a python3
# found first on PATH (a venv, conda) may lack them, so do not search PATH.
find_program(TWC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
  DOC "Python 3 with numpy and vtkmodules, used to generate Data/ examples")

set(TWC_EXAMPLES_DIR "${CMAKE_BINARY_DIR}/Data" CACHE INTERNAL
  "Folder of the generated examples wave.pvd and beam.pvd")
set(_script "${CMAKE_CURRENT_SOURCE_DIR}/make_examples.py")

# Check the modules now, so a missing one is a clear configure message
# rather than a traceback in the middle of the build.
set(TWC_EXAMPLES_AVAILABLE OFF CACHE INTERNAL "Data/ examples are built")
if(TWC_PYTHON3)
  execute_process(
    COMMAND "${TWC_PYTHON3}" -c "import numpy, vtkmodules.vtkIOXML"
    RESULT_VARIABLE _twc_py_ok OUTPUT_QUIET ERROR_QUIET)
  if(_twc_py_ok EQUAL 0)
    set(TWC_EXAMPLES_AVAILABLE ON CACHE INTERNAL "Data/ examples are built")
  endif()
endif()
if(NOT TWC_EXAMPLES_AVAILABLE)
  message(WARNING "Data: ${TWC_PYTHON3} cannot import numpy and vtkmodules; "
    "the examples in ${TWC_EXAMPLES_DIR} will not be generated.")
  return()
endif()

# The .pvd files are written last by the script, so they are the outputs:
# the command reruns only when the script changes or an output is missing.
add_custom_command(
  OUTPUT "${TWC_EXAMPLES_DIR}/wave.pvd" "${TWC_EXAMPLES_DIR}/beam.pvd"
  COMMAND "${TWC_PYTHON3}" "${_script}" "${TWC_EXAMPLES_DIR}"
  DEPENDS "${_script}"
  COMMENT "Generating example sequences wave.pvd, beam.pvd in ${TWC_EXAMPLES_DIR}"
  VERBATIM)
add_custom_target(twc_examples ALL
  DEPENDS "${TWC_EXAMPLES_DIR}/wave.pvd" "${TWC_EXAMPLES_DIR}/beam.pvd")
