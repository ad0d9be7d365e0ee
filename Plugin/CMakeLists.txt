# The ParaView plugin: the modules TWC::Filters and TWC::IO (built by the
# top-level CMakeLists.txt) with their server-manager XML. Client-server
# wrapping comes with MODULES.
paraview_add_plugin(TWCPlugin
  VERSION "${PROJECT_VERSION}"
  MODULES TWC::Filters TWC::IO
  SERVER_MANAGER_XML TWC.xml)
