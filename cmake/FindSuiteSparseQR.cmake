# Debian's SuiteSparse 5.x ships no CMake package: find SuiteSparseQR and CHOLMOD by hand.
find_path(SuiteSparseQR_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse)
find_library(SuiteSparseQR_LIBRARY spqr)
find_library(SuiteSparseQR_CHOLMOD_LIBRARY cholmod)
find_library(SuiteSparseQR_CONFIG_LIBRARY suitesparseconfig)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparseQR DEFAULT_MSG
  SuiteSparseQR_INCLUDE_DIR SuiteSparseQR_LIBRARY SuiteSparseQR_CHOLMOD_LIBRARY
  SuiteSparseQR_CONFIG_LIBRARY)
if(SuiteSparseQR_FOUND AND NOT TARGET SuiteSparse::SPQR)
  add_library(SuiteSparse::SPQR INTERFACE IMPORTED)
  set_target_properties(SuiteSparse::SPQR PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparseQR_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES
      "${SuiteSparseQR_LIBRARY};${SuiteSparseQR_CHOLMOD_LIBRARY};${SuiteSparseQR_CONFIG_LIBRARY}")
endif()
mark_as_advanced(SuiteSparseQR_INCLUDE_DIR SuiteSparseQR_LIBRARY SuiteSparseQR_CHOLMOD_LIBRARY
  SuiteSparseQR_CONFIG_LIBRARY)
