# This folder is added once, by vtk_module_build (top-level CMakeLists.txt),
# because it holds the VTK module TWC::IO (vtk.module). It also defines the
# static VTK adapter library twc_vtkio that the command-line tool, the
# benchmarks and both modules link.

# The VTK adapter: temporal datasets as users have them (PVD, .series, numbered
# files, Exodus II) to twc::Sequence and back. The .twc format lives in Format/,
# a separate target.
add_library(twc_vtkio STATIC
  twcVTKSequence.cxx     # every input form -> twc::Sequence
  twcVTKSeriesWriter.cxx # twc::Sequence -> VTK datasets, PVD collections
  twcVTKComposite.cxx    # composite datasets <-> one point set and a block table
  twcGLTFInput.cxx       # glTF animations through vtkGLTFReader
  twcVTKPartition.cxx    # spatial pieces through vtkRedistributeDataSetFilter
  twcVTKPieces.cxx)      # a partitioned series read piece by piece
target_include_directories(twc_vtkio PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(twc_vtkio
  PUBLIC
    twc_core
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::CommonExecutionModel
    VTK::IOCore
    VTK::FiltersCore # vtkAppendPolyData
    VTK::IOGeometry # vtkGLTFReader
    VTK::IOLegacy
    VTK::IOXML
    VTK::IOPLY
    ParaView::VTKExtensionsIOCore
    ParaView::VTKExtensionsMisc
    # Its interface names NetCDF::NetCDF and hdf5::hdf5: dev.sh installs
    # libnetcdf-dev and libhdf5-dev so that these targets exist.
    VTK::IOExodus
    VTK::IOIOSS # vtkIOSSReader: Exodus files as ParaView 5.11 opens them
  PRIVATE
    twc_format # twcOutput: outputs that are complete or absent
    VTK::FiltersParallelDIY2 # vtkRedistributeDataSetFilter (twcVTKPartition)
    VTK::ParallelCore) # vtkMultiProcessController (twcVTKPartition)
target_compile_options(twc_vtkio PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

# The VTK module TWC::IO: vtkTWCReader and vtkTWCWriter.
vtk_module_add_module(TWC::IO
  CLASSES
    vtkTWCReader
    vtkTWCWriter
  # One file from the ranks of a parallel run (the writer's), on the ranks'
  # helpers of TWC::Filters (vtkTWCRanks).
  SOURCES
    twcVTKParallel.cxx
  PRIVATE_HEADERS
    twcVTKParallel.h)
vtk_module_link(TWC::IO
  PRIVATE
    $<BUILD_INTERFACE:twc_format>
    $<BUILD_INTERFACE:twc_vtkio>)
vtk_module_compile_options(TWC::IO PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
