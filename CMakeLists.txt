cmake_minimum_required(VERSION 3.16)
# ParaView's VTK looks for MPI's C bindings, hence C as well as CXX.
project(TWC VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

option(TWC_BUILD_TESTING "Build the tests" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer on everything TWC builds
# (./dev.sh test builds a second tree with it): any report aborts the
# program, so that a test with one fails. Programs that are not ours
# (pvpython, pvbatch, paraview, python3) load our libraries with the
# sanitizer runtimes preloaded (Testing/Python/CMakeLists.txt).
option(TWC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(TWC_SANITIZE)
  set(_twc_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${_twc_sanitize} -g1)
  add_link_options(${_twc_sanitize})
  # Where the reports go (ASAN_OPTIONS/UBSAN_OPTIONS log_path): ./dev.sh
  # fails the run if any file appears there.
  set(TWC_SANITIZER_LOG_DIR "${CMAKE_BINARY_DIR}/sanitizer-logs")
endif()

# Debian's ParaView 5.11 and the VTK 9.2 it bundles. Asking for the few
# components we use avoids the Qt development packages a full find needs.
find_package(ParaView 5.11 REQUIRED
  COMPONENTS RemotingCore RemotingServerManager VTKExtensionsIOCore VTKExtensionsMisc)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonSystem
  IOCore IOLegacy IOXML IOGeometry IOPLY IOExodus FiltersCore
  FiltersParallelDIY2 # vtkRedistributeDataSetFilter: twc encode --pieces
  ParallelCore)       # vtkMultiProcessController: the writer under MPI
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)

# The path of the project's shared data (read-only, never copied in), without
# "..": ParaView 5.11's glTF reader loses a file's animations when its path
# holds one (it reports no time steps).
get_filename_component(_twc_shared "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(TWC_SHARED_DATA_DIR "${_twc_shared}" CACHE PATH
  "Folder of the shared real sequences used by tests and benchmarks")

add_subdirectory(Filters/Core)
add_subdirectory(IO/Format)

# The VTK modules TWC::Filters (Filters/) and TWC::IO (IO/, which also defines
# the static adapter twc_vtkio), built with VTK's module system so that the
# ParaView plugin and the Python package wrap them as VTK's own modules are.
include(GNUInstallDirs)
vtk_module_scan(
  MODULE_FILES
    "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
    "${CMAKE_CURRENT_SOURCE_DIR}/IO/vtk.module"
  REQUEST_MODULES TWC::Filters TWC::IO
  PROVIDES_MODULES TWC_MODULES
  HIDE_MODULES_FROM_CACHE ON)
# Shared, so that the plugin and the Python package load one copy of them.
# vtk_module_build, vtk_module_wrap_python and paraview_plugin_build take the
# library type from BUILD_SHARED_LIBS (up to the unset() below); the core
# libraries name theirs, STATIC, explicitly.
set(BUILD_SHARED_LIBS ON)
vtk_module_build(
  MODULES ${TWC_MODULES}
  PACKAGE TWC
  INSTALL_HEADERS OFF
  VERSION "${PROJECT_VERSION}"
  SOVERSION 1)

# The Python package `twc` (import twc from /usr/bin/python3 or pvpython with
# PYTHONPATH=<build>/${TWC_PYTHON_DESTINATION}): the modules wrapped as VTK's
# own are, plus Plugin/twc/__init__.py and the numpy API (Python/).
# lib/python3.X/dist-packages because Debian's python3 looks there under both
# prefixes, /usr/local (the default) and /usr; lib/python3/dist-packages is
# on its path only under /usr, and the multiarch libdir under neither.
if(Python3_VERSION_MAJOR AND Python3_VERSION_MINOR)
  set(_twc_python_dir "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
else()
  set(_twc_python_dir "lib/python3/dist-packages")
endif()
set(TWC_PYTHON_DESTINATION "${_twc_python_dir}" CACHE STRING
  "Where the Python package twc goes, relative to the build and install prefixes")
mark_as_advanced(TWC_PYTHON_DESTINATION)
# Installed, the Python modules find the module libraries (in
# CMAKE_INSTALL_LIBDIR) relative to their own folder.
file(RELATIVE_PATH _twc_python_to_libdir "/${TWC_PYTHON_DESTINATION}/twc" "/${CMAKE_INSTALL_LIBDIR}")
set(_twc_install_rpath "${CMAKE_INSTALL_RPATH}")
list(APPEND CMAKE_INSTALL_RPATH "$ORIGIN/${_twc_python_to_libdir}")
vtk_module_wrap_python(
  MODULES ${TWC_MODULES}
  TARGET TWC::Python
  PYTHON_PACKAGE twc
  MODULE_DESTINATION "${TWC_PYTHON_DESTINATION}"
  BUILD_STATIC OFF
  INSTALL_HEADERS OFF)
set(CMAKE_INSTALL_RPATH "${_twc_install_rpath}")
configure_file("${CMAKE_CURRENT_SOURCE_DIR}/Plugin/twc/__init__.py"
  "${CMAKE_BINARY_DIR}/${TWC_PYTHON_DESTINATION}/twc/__init__.py" COPYONLY)
install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/twc/__init__.py"
  DESTINATION "${TWC_PYTHON_DESTINATION}/twc")

# The ParaView plugin TWCPlugin (Plugin/: paraview.plugin, server-manager XML)
# into <build>/lib/paraview-5.11/plugins/TWCPlugin: point PV_PLUGIN_PATH there.
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS TWC_PLUGINS
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)
# No XML documentation: it would need Qt's help tools.
paraview_plugin_build(
  PLUGINS ${TWC_PLUGINS}
  LIBRARY_SUBDIRECTORY "paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins"
  PLUGINS_FILE_NAME "twc.plugins.xml"
  DISABLE_XML_DOCUMENTATION ON
  INSTALL_HEADERS OFF)
unset(BUILD_SHARED_LIBS)

add_subdirectory(Tools)
add_subdirectory(Data)
find_package(pybind11 CONFIG)
if(pybind11_FOUND)
  add_subdirectory(Python)
endif()

if(TWC_BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif()
