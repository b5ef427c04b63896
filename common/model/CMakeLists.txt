sextant_library(model PUBLIC sextant::rigidity sextant::record nlohmann_json::nlohmann_json)
