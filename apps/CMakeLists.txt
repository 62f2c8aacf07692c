find_package(nlohmann_json 3.10 REQUIRED)

add_executable(panelmark
  panelmark/main.cpp
  panelmark/cli.cpp
  panelmark/json_output.cpp
  panelmark/commands/all_commands.cpp
  panelmark/commands/rig_command.cpp
  panelmark/commands/demo_command.cpp
)
target_include_directories(panelmark PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(panelmark PRIVATE pm_engine nlohmann_json::nlohmann_json)
panelmark_target_defaults(panelmark)
