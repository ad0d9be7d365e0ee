# The VTK-free core of the codec: transform, quantization, metrics.
add_library(twc_core STATIC
  twcAllocator.cxx
  twcGGDModel.cxx
  twcInputCheck.cxx
  twcLifting.cxx
  twcArrayMetrics.cxx
  twcMetrics.cxx
  twcParallel.cxx
  twcQuantizer.cxx
  twcSequence.cxx)
target_include_directories(twc_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# vtkSMPTools is the thread pool behind twc::parallelFor (twcParallel.cxx only).
target_link_libraries(twc_core PRIVATE VTK::CommonCore)
target_compile_options(twc_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -O3>)
# The lifting and quantizer kernels compute a + b*c with one rounding per
# operation on every machine: no fused multiply-add where the target has one
# (GCC contracts by default), so that transforms are the same everywhere.
set_source_files_properties(twcLifting.cxx twcQuantizer.cxx PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>")
# Boost.Math (headers only) for the incomplete gamma function of the GGD model.
find_package(Boost 1.74 REQUIRED)
target_link_libraries(twc_core PRIVATE Boost::headers)

# The mesh check: the one target that compiles CGAL (heavy: about 12 s and
# 1 GB a translation unit), apart from the core so that nothing else waits
# for it. It names the connectivity coder that applies, hence twc_format.
find_package(CGAL 5.5 REQUIRED)
add_library(twc_meshcheck STATIC twcMeshCheck.cxx)
target_include_directories(twc_meshcheck PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(twc_meshcheck PUBLIC twc_core twc_format PRIVATE CGAL::CGAL)
target_compile_options(twc_meshcheck PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
