find_package(nlohmann_json 3.10 REQUIRED)

# One source file per subcommand in panelmark/commands/ (registered in all_commands.cpp).
file(GLOB PANELMARK_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/panelmark/commands/*.cpp)
add_executable(panelmark
  panelmark/main.cpp
  panelmark/cli.cpp
  panelmark/json_output.cpp
  ${PANELMARK_COMMAND_SOURCES}
)
target_include_directories(panelmark PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(panelmark PRIVATE pm_engine nlohmann_json::nlohmann_json)
if(TARGET pm_db)
  target_link_libraries(panelmark PRIVATE pm_db)
endif()
panelmark_target_defaults(panelmark)
