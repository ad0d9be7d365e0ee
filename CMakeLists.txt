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

# Debian's ParaView 5.11 and the VTK 9.2 it bundles. Asking for the few
# components we use avoids the Qt development packages a full find needs.
find_package(ParaView 5.11 REQUIRED
  COMPONENTS RemotingCore RemotingServerManager VTKExtensionsIOCore VTKExtensionsMisc)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonSystem
  IOCore IOLegacy IOXML IOGeometry IOPLY IOExodus FiltersCore)
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)

# The path of the project's shared data (read-only, never copied in).
set(TWC_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real sequences used by tests and benchmarks")

add_subdirectory(Filters/Core)
add_subdirectory(IO/Format)
add_subdirectory(IO)
add_subdirectory(Tools)
add_subdirectory(Data)

if(TWC_BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif()
