# sextant::record: the channels of a run (channels.h, the contract of run.mcap and of the live
# view), their encoders, and a small MCAP writer and reader (zstd chunks; libzstd from Debian).
# No DDS: the IDL text of the /dds channels' schemas is embedded at build time from idl/*.idl.
find_package(zstd REQUIRED)
find_package(Threads REQUIRED)

set(SEXTANT_RECORD_IDL sensing command)
set(idl_files)
foreach(name IN LISTS SEXTANT_RECORD_IDL)
  list(APPEND idl_files ${PROJECT_SOURCE_DIR}/idl/${name}.idl)
endforeach()
set(idl_text_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/idl_text.cpp)
add_custom_command(OUTPUT ${idl_text_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${idl_text_cpp} "-DNAMES=${SEXTANT_RECORD_IDL}"
    -DIDL_DIR=${PROJECT_SOURCE_DIR}/idl -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "Embedding the IDL text of ${SEXTANT_RECORD_IDL}"
  VERBATIM)

sextant_library(record PUBLIC sextant::geometry nlohmann_json::nlohmann_json
  PRIVATE zstd::libzstd_shared Threads::Threads)
target_sources(sextant_record PRIVATE ${idl_text_cpp})
