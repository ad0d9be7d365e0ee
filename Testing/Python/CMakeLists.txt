# ParaView and Python tests of the plugin and the Python package. Each needs
# a ParaView program from the Debian packages; a missing one drops its test
# with a message (exit code 77 is a skip, e.g. without ../shared/data).
find_program(TWC_PVPYTHON pvpython)
find_program(TWC_PVBATCH pvbatch)
find_program(TWC_PARAVIEW paraview)
find_program(TWC_XVFB_RUN xvfb-run)
find_program(TWC_MPIRUN mpirun)

set(_here "${CMAKE_CURRENT_SOURCE_DIR}")
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(_plugin $<TARGET_FILE:TWCPlugin>)
set(_plugin_dir $<TARGET_FILE_DIR:TWCPlugin>)
set(_python_dir "${CMAKE_BINARY_DIR}/${TWC_PYTHON_DESTINATION}")

if(TWC_PVPYTHON)
  # forward -> quantize (2 bpvf) -> inverse on the shared COW, SaveData, OpenDataFile.
  add_test(NAME twc_paraview_cow
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_cow_pipeline.py"
      --plugin ${_plugin} --twc $<TARGET_FILE:twc> --python3 "${TWC_PYTHON3}"
      --npz2pvd "${CMAKE_SOURCE_DIR}/Testing/tools/npz_to_series.py"
      --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/cow")
  set_tests_properties(twc_paraview_cow PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
else()
  message(STATUS "Testing/Python: no pvpython, twc_paraview_cow not added")
endif()

if(TWC_PVPYTHON)
  # Lossy fields through SaveData (per-array and default bounds, gathered and
  # streamed) and OpenDataFile, on the shared CalculiX plate.
  add_test(NAME twc_paraview_fields
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_fields.py"
      --plugin ${_plugin} --twc $<TARGET_FILE:twc>
      --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/fields")
  set_tests_properties(twc_paraview_fields PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

if(TWC_PVPYTHON)
  # Every kind of VTK input (image data, table, empty grid, one step, PVD,
  # multiblock, Exodus, glTF, .twc) through every filter, the reader and the
  # writer: a correct answer or an error in words, never a crash or a hang.
  # Each input runs in its own pvpython, so that a crash fails that case by
  # name. Inputs from the shared data or the examples are skipped when absent.
  add_test(NAME twc_paraview_input_types
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_input_types.py"
      --pvpython "${TWC_PVPYTHON}" --plugin ${_plugin} --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}" --shared "${TWC_SHARED_DATA_DIR}"
      --work "${_work}/input_types")
  # About 6 min alone on 2 cores since composite inputs run every operation for real.
  set_tests_properties(twc_paraview_input_types PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1800)
endif()

if(TWC_PVPYTHON)
  # Composite inputs (issue 9): mug.e through the IOSS and Exodus II readers,
  # CesiumMan.glb, Group Datasets of the COW through Transform, Quantizer,
  # inverse, Temporal Error, SaveData and the reader: the input's type and
  # blocks back, the KG error per block; the CLI's and SaveData's files of
  # mug.e the same bytes with the same twc compare figures; the decoded mug.e
  # saved back to .e reopens with its 21 time steps; an image and a table get
  # an error in words.
  add_test(NAME twc_paraview_composite
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_composite.py"
      --plugin ${_plugin} --twc $<TARGET_FILE:twc> --python3 "${TWC_PYTHON3}"
      --npz2pvd "${CMAKE_SOURCE_DIR}/Testing/tools/npz_to_series.py"
      --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/composite")
  set_tests_properties(twc_paraview_composite PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()

if(TWC_PVPYTHON)
  # A long sequence (20 000 points, 600 steps from a Programmable Source)
  # through SaveData, streamed in segments: a 2.x file of many segments, the
  # reader stepping through it with one decode per segment, the points within
  # the writer's errors, and the peak memory of both bounded by a few segments
  # (below the raw sequence, which a writer that gathers every step exceeds).
  add_test(NAME twc_paraview_long_sequence
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_long_sequence.py"
      --plugin ${_plugin} --work "${_work}/long_sequence")
  set_tests_properties(twc_paraview_long_sequence PROPERTIES TIMEOUT 300)
endif()

if(TWC_PVPYTHON AND TWC_EXAMPLES_AVAILABLE)
  # What the plugin tells its user: the writer's size, rate and errors (those
  # of twc compare), the reader's information properties, Target and Levels
  # by name, progress that never steps back, the documented Python names.
  add_test(NAME twc_paraview_feedback
    COMMAND "${TWC_PVPYTHON}" --force-offscreen-rendering "${_here}/test_feedback.py"
      --plugin ${_plugin} --twc $<TARGET_FILE:twc> --examples "${TWC_EXAMPLES_DIR}"
      --work "${_work}/feedback")
  set_tests_properties(twc_paraview_feedback PROPERTIES TIMEOUT 600)
endif()

if(TWC_PARAVIEW AND TWC_XVFB_RUN AND TWC_EXAMPLES_AVAILABLE)
  # The real GUI under Xvfb: plugin from PV_PLUGIN_PATH, .twc opened, colours checked.
  add_test(NAME twc_paraview_gui
    COMMAND "${TWC_PYTHON3}" "${_here}/gui_test.py" --paraview "${TWC_PARAVIEW}"
      --xvfb-run "${TWC_XVFB_RUN}" --plugin-dir ${_plugin_dir} --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}" --work "${_work}/gui")
  set_tests_properties(twc_paraview_gui PROPERTIES TIMEOUT 600)
  # The same composite inputs in the GUI, rendered: no crash, the blocks back.
  add_test(NAME twc_paraview_gui_composite
    COMMAND "${TWC_PYTHON3}" "${_here}/gui_composite_test.py" --paraview "${TWC_PARAVIEW}"
      --xvfb-run "${TWC_XVFB_RUN}" --plugin-dir ${_plugin_dir}
      --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/gui_composite")
  set_tests_properties(twc_paraview_gui_composite PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
else()
  message(STATUS "Testing/Python: no paraview or xvfb-run, twc_paraview_gui not added")
endif()

if(TWC_PVBATCH AND TWC_MPIRUN AND TWC_EXAMPLES_AVAILABLE)
  # mpirun -np 2 pvbatch: the serial reader's data on rank 0, empty pieces elsewhere.
  add_test(NAME twc_paraview_mpi
    COMMAND "${TWC_PYTHON3}" "${_here}/mpi_test.py" --mpirun "${TWC_MPIRUN}"
      --pvbatch "${TWC_PVBATCH}" --plugin ${_plugin} --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}" --work "${_work}/mpi")
  set_tests_properties(twc_paraview_mpi PROPERTIES TIMEOUT 600 PROCESSORS 2)
  # A composite dataset in pieces: mug.e through IOSS and Redistribute DataSet
  # on 2 ranks saved at a KG target, read back on 1, 2 and 3 ranks (about 20 s).
  add_test(NAME twc_paraview_mpi_composite
    COMMAND "${TWC_PYTHON3}" "${_here}/mpi_composite_test.py" --mpirun "${TWC_MPIRUN}"
      --pvbatch "${TWC_PVBATCH}" --plugin ${_plugin} --twc $<TARGET_FILE:twc>
      --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/mpi_composite")
  set_tests_properties(twc_paraview_mpi_composite PROPERTIES TIMEOUT 600 PROCESSORS 2 SKIP_RETURN_CODE 77)
else()
  message(STATUS "Testing/Python: no pvbatch or mpirun, twc_paraview_mpi not added")
endif()

find_program(TWC_PVSERVER pvserver)
if(TWC_PVSERVER AND TWC_PVPYTHON AND TWC_MPIRUN AND TWC_EXAMPLES_AVAILABLE)
  # Client-server: mpirun -np 2 pvserver (a free port chosen by the system,
  # always stopped by the driver) and a pvpython client with Connect(): the
  # plugin loaded on the server, a 4-piece file read on both ranks, Temporal
  # Error, the writer's file of one piece per rank. About 11 s (20 s beside a build).
  add_test(NAME twc_paraview_server
    COMMAND "${TWC_PYTHON3}" "${_here}/server_test.py" --mpirun "${TWC_MPIRUN}"
      --pvserver "${TWC_PVSERVER}" --pvpython "${TWC_PVPYTHON}" --plugin ${_plugin}
      --twc $<TARGET_FILE:twc> --examples "${TWC_EXAMPLES_DIR}" --work "${_work}/server"
      --deadline 240)
  set_tests_properties(twc_paraview_server PROPERTIES TIMEOUT 300 PROCESSORS 2)
else()
  message(STATUS "Testing/Python: no pvserver, pvpython or mpirun, twc_paraview_server not added")
endif()

if(TWC_EXAMPLES_AVAILABLE)
  # import twc from /usr/bin/python3: writer -> reader on the beam example, arrays kept.
  add_test(NAME twc_python_package
    COMMAND "${TWC_PYTHON3}" "${_here}/test_python_package.py" --twc $<TARGET_FILE:twc>
      --examples "${TWC_EXAMPLES_DIR}" --work "${_work}/python")
  set_tests_properties(twc_python_package PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${_python_dir}")
endif()

if(TARGET _twccore)
  # The numpy API (twc.compress, twc.decompress, twc.info; Python/) under
  # pytest in /usr/bin/python3, the docstrings' examples included: round
  # trips, the bytes against `twc encode`'s, frames and levels, errors. The
  # cow cases skip without ../shared/data; 77 (skip) without pytest.
  add_test(NAME twc_python_numpy
    COMMAND "${TWC_PYTHON3}" "${CMAKE_SOURCE_DIR}/Python/test_numpy_api.py"
      --twc $<TARGET_FILE:twc> --shared "${TWC_SHARED_DATA_DIR}" --work "${_work}/numpy")
  set_tests_properties(twc_python_numpy PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${_python_dir}")
endif()

# The server-manager XML: no nested properties, documented, menus, warnings, factories.
add_test(NAME twc_plugin_xml
  COMMAND "${TWC_PYTHON3}" "${_here}/test_plugin_xml.py" "${CMAKE_SOURCE_DIR}/Plugin/TWC.xml"
    "${CMAKE_SOURCE_DIR}/IO/Format/twcCodec.h")

# In a sanitizer build (TWC_SANITIZE), the ParaView and Python programs are
# not instrumented but load our instrumented libraries: they need the
# runtimes preloaded. Leaks are not looked for in them (Python and ParaView
# keep objects to exit by design); reports go to the log path that
# ./dev.sh checks, as well as failing the program.
if(TWC_SANITIZE)
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so
    OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libubsan.so
    OUTPUT_VARIABLE _ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_property(_twc_python_tests DIRECTORY PROPERTY TESTS)
  foreach(_test IN LISTS _twc_python_tests)
    set_property(TEST ${_test} APPEND PROPERTY ENVIRONMENT
      "LD_PRELOAD=${_asan}:${_ubsan}"
      "ASAN_OPTIONS=detect_leaks=0:halt_on_error=1:log_path=${TWC_SANITIZER_LOG_DIR}/asan"
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:log_path=${TWC_SANITIZER_LOG_DIR}/ubsan")
  endforeach()
endif()
