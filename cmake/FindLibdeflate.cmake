# Debian's libdeflate 1.14 ships no CMake package: find it by hand (run.mcap's CRC-32, whose
# libdeflate_crc32 uses the carry-less multiply where the CPU has it: sextant::record).
find_path(Libdeflate_INCLUDE_DIR libdeflate.h)
find_library(Libdeflate_LIBRARY deflate)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Libdeflate DEFAULT_MSG Libdeflate_INCLUDE_DIR Libdeflate_LIBRARY)
if(Libdeflate_FOUND AND NOT TARGET Libdeflate::Libdeflate)
  add_library(Libdeflate::Libdeflate INTERFACE IMPORTED)
  set_target_properties(Libdeflate::Libdeflate PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${Libdeflate_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${Libdeflate_LIBRARY}")
endif()
mark_as_advanced(Libdeflate_INCLUDE_DIR Libdeflate_LIBRARY)
