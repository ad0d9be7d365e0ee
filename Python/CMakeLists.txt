# The numpy API of the Python package twc (twc.compress, twc.decompress,
# twc.info): the pybind11 module _twccore over the VTK-free core, beside the
# VTK-wrapped modules in <build>/${TWC_PYTHON_DESTINATION}/twc and installed
# there. Debian's python3-pybind11 (the top-level file adds this folder only
# when find_package(pybind11 CONFIG) finds it).
set(_twc_package_dir "${CMAKE_BINARY_DIR}/${TWC_PYTHON_DESTINATION}/twc")

pybind11_add_module(_twccore MODULE twcPython.cxx)
target_link_libraries(_twccore PRIVATE twc_format)
target_compile_options(_twccore PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# The core's static libraries link VTK::CommonCore (its thread pool): the
# system's libvtkCommonCore-pv5.11, found without an RPATH of ours.
set_target_properties(_twccore PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${_twc_package_dir}")
install(TARGETS _twccore LIBRARY DESTINATION "${TWC_PYTHON_DESTINATION}/twc")

# The Python half (argument checks, shapes, dtypes), copied into the build
# tree's package by CMake (again whenever it changes).
set(_twc_python_sources numpy_api.py)
foreach(_file IN LISTS _twc_python_sources)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/twc/${_file}" "${_twc_package_dir}/${_file}" COPYONLY)
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/twc/${_file}" DESTINATION "${TWC_PYTHON_DESTINATION}/twc")
endforeach()

# Its test, twc_python_numpy (test_numpy_api.py), is registered in
# Testing/Python, after enable_testing().
