# OpenSSL's libcrypto: the checks of a credential set before a participant (credential_check.cpp).
sextant_library(dds PUBLIC sextant::core sextant::app sextant::msgs fastrtps fastcdr
  PRIVATE spdlog::spdlog OpenSSL::Crypto)
