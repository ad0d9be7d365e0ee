# The command-line tool.
add_executable(twc twc.cxx)
target_link_libraries(twc PRIVATE twc_format twc_meshcheck twc_vtkio)
target_compile_definitions(twc PRIVATE TWC_VERSION="${PROJECT_VERSION}")
target_compile_options(twc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
install(TARGETS twc RUNTIME DESTINATION bin)
