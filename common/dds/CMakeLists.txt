# OpenSSL's libcrypto: the checks of a credential set before a participant (credential_check.cpp).
sextant_library(dds PUBLIC sextant::core sextant::app sextant::msgs fastrtps fastcdr
  PRIVATE spdlog::spdlog OpenSSL::Crypto)

# The topic QoS profiles (deploy/profiles/topics.xml) built in, so that every program, an agent
# program built elsewhere included, has them whatever profile file it is given.
set(topics_xml ${PROJECT_SOURCE_DIR}/deploy/profiles/topics.xml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${topics_xml})
file(READ ${topics_xml} SEXTANT_TOPICS_XML)
configure_file(topic_profiles.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/topic_profiles.cpp @ONLY)
target_sources(sextant_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/topic_profiles.cpp)
target_include_directories(sextant_dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
