# The VTK-free .twc format: entropy coding, connectivity, container, codec.
add_library(twc_format STATIC
  twcArrayCoder.cxx
  twcBandCoder.cxx
  twcBlocks.cxx
  twcCellCoder.cxx
  twcCodec.cxx
  twcCollective.cxx
  twcCodingOrder.cxx
  twcConnectivityCoder.cxx
  twcContainer.cxx
  twcDecoder.cxx
  twcDisplacement.cxx
  twcFieldCoder.cxx
  twcGroupCoder.cxx
  twcMeshPrediction.cxx
  twcHeader.cxx
  twcInfo.cxx
  twcMemory.cxx
  twcOutput.cxx
  twcPieceBlocks.cxx
  twcPieces.cxx
  twcRateControl.cxx
  twcSegment.cxx
  twcStreamEncoder.cxx
  twcValenceCoder.cxx)
target_include_directories(twc_format PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(twc_format PUBLIC twc_core PRIVATE zstd::libzstd_shared ZLIB::ZLIB)
target_compile_options(twc_format PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -O3>)
