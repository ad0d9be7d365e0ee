# The VTK adapter: temporal datasets as users have them (PVD, .series, numbered
# files, Exodus II) to twc::Sequence and back. The .twc format lives in Format/,
# a separate target.
add_library(twc_vtkio STATIC twcVTKSequence.cxx)
target_include_directories(twc_vtkio PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(twc_vtkio
  PUBLIC
    twc_core
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::CommonExecutionModel
    VTK::IOCore
    VTK::IOLegacy
    VTK::IOXML
    VTK::IOPLY
    ParaView::VTKExtensionsIOCore
    ParaView::VTKExtensionsMisc
    # The VTK::IOExodus target's interface names NetCDF::NetCDF and hdf5::hdf5,
    # which exist only when libnetcdf-dev and libhdf5-dev are installed (the
    # toolchain does not install them), so linking the target fails to
    # configure. The shared library records its own dependencies and
    # vtkExodusIIReader.h needs nothing from them: link the library file.
    $<TARGET_FILE:VTK::IOExodus>)
target_compile_options(twc_vtkio PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
