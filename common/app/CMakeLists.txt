sextant_library(app PUBLIC sextant::base CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog)
add_dependencies(sextant_app sextant_data)  # the programs find their data in build/share/sextant
# Every program's --version (app::version()).
target_compile_definitions(sextant_app PRIVATE SEXTANT_VERSION="${PROJECT_VERSION}")
