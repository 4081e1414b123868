# IFC++ (Debian's libifcplusplus-dev) ships no CMake package: this finds its two libraries
# (IfcPlusPlus, and carve for the geometry) and makes the target IfcPlusPlus::IfcPlusPlus.
find_path(IfcPlusPlus_INCLUDE_DIR ifcpp/reader/ReaderSTEP.h)
find_library(IfcPlusPlus_LIBRARY IfcPlusPlus)
find_library(IfcPlusPlus_carve_LIBRARY carve)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(IfcPlusPlus
  REQUIRED_VARS IfcPlusPlus_LIBRARY IfcPlusPlus_carve_LIBRARY IfcPlusPlus_INCLUDE_DIR)
if(IfcPlusPlus_FOUND AND NOT TARGET IfcPlusPlus::IfcPlusPlus)
  add_library(IfcPlusPlus::carve UNKNOWN IMPORTED)
  set_target_properties(IfcPlusPlus::carve PROPERTIES IMPORTED_LOCATION "${IfcPlusPlus_carve_LIBRARY}")
  add_library(IfcPlusPlus::IfcPlusPlus UNKNOWN IMPORTED)
  set_target_properties(IfcPlusPlus::IfcPlusPlus PROPERTIES
    IMPORTED_LOCATION "${IfcPlusPlus_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${IfcPlusPlus_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES IfcPlusPlus::carve)
endif()
mark_as_advanced(IfcPlusPlus_INCLUDE_DIR IfcPlusPlus_LIBRARY IfcPlusPlus_carve_LIBRARY)
