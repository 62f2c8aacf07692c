find_package(nlohmann_json 3.10 REQUIRED)

# The station controllers that the command line and the GUI both call (engine + store).
add_library(pm_station STATIC
  station/setup_session.cpp
  station/track_session.cpp
)
target_include_directories(pm_station PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pm_station PUBLIC pm_engine pm_db PRIVATE nlohmann_json::nlohmann_json)
panelmark_target_defaults(pm_station)

# One source file per subcommand in panelmark/commands/ (registered in all_commands.cpp).
file(GLOB PANELMARK_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/panelmark/commands/*.cpp)
add_executable(panelmark
  panelmark/main.cpp
  panelmark/cli.cpp
  panelmark/json_output.cpp
  ${PANELMARK_COMMAND_SOURCES}
)
target_include_directories(panelmark PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(panelmark PRIVATE pm_station pm_engine pm_db nlohmann_json::nlohmann_json)
panelmark_target_defaults(panelmark)
