find_package(nlohmann_json 3.10 REQUIRED)
target_sources(pm_engine PRIVATE
  json_io.cpp
  dataset.cpp
  truth.cpp
  dataset_writer.cpp
)
target_link_libraries(pm_engine PRIVATE nlohmann_json::nlohmann_json)
