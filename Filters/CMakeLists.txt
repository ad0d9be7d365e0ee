# The VTK module TWC::Filters (see vtk.module), built by vtk_module_build from
# the top-level CMakeLists.txt. The classes only move data between VTK and the
# VTK-free core (Filters/Core, IO/Format), which they link privately: nothing
# of the core shows in the wrapped headers.
vtk_module_add_module(TWC::Filters
  CLASSES
    vtkTemporalWaveletFilter
    vtkTemporalWaveletQuantizer
    vtkTemporalErrorFilter
  # Shared by the filters and the writer of TWC::IO; not wrapped.
  PRIVATE_CLASSES
    vtkTWCCoefficients
    vtkTWCTemporalGather
    vtkTWCRanks
    vtkTWCThreads)
# The core libraries are static: $<BUILD_INTERFACE:...> keeps them out of the
# installed module's interface, where they would be meaningless.
vtk_module_link(TWC::Filters
  PRIVATE
    $<BUILD_INTERFACE:twc_core>
    $<BUILD_INTERFACE:twc_format>
    $<BUILD_INTERFACE:twc_vtkio>)
vtk_module_compile_options(TWC::Filters PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
