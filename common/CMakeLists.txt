# sextant::core: the mathematics and models. Never includes a DDS header.
file(GLOB SEXTANT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sextant/core/*.cpp)
add_library(sextant_core ${SEXTANT_CORE_SOURCES})
add_library(sextant::core ALIAS sextant_core)
sextant_warnings(sextant_core)
target_include_directories(sextant_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sextant_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp SuiteSparse::SPQR spdlog::spdlog)

# sextant::dds: DDS glue shared by agent and coordinator (participants, QoS, topics).
if(SEXTANT_BUILD_DDS)
  file(GLOB SEXTANT_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sextant/dds/*.cpp)
  if(SEXTANT_DDS_SOURCES)
    add_library(sextant_dds ${SEXTANT_DDS_SOURCES})
    add_library(sextant::dds ALIAS sextant_dds)
    sextant_warnings(sextant_dds)
    target_include_directories(sextant_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(sextant_dds PUBLIC sextant::core sextant::msgs fastrtps fastcdr
      PRIVATE spdlog::spdlog)
    target_compile_definitions(sextant_dds PUBLIC
      SEXTANT_PROFILES_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles")
  endif()
endif()
