# GUI tests: real Qt widgets under Xvfb (panelmark.sh runs ctest inside xvfb-run).
add_executable(test_gui test_main_window.cpp)
target_link_libraries(test_gui PRIVATE pm_gui Qt6::Test GTest::gtest)
panelmark_target_defaults(test_gui)
# The translations are embedded in the test binary as in the application.
qt_add_translations(test_gui
  TS_FILES
    ${PROJECT_SOURCE_DIR}/translations/panelmark_fr.ts
    ${PROJECT_SOURCE_DIR}/translations/panelmark_de.ts
  RESOURCE_PREFIX /i18n)
add_dependencies(test_gui panelmark)
# One ctest entry for the whole binary: its tests share one rendered recording and run in order.
add_test(NAME gui.main_window COMMAND test_gui WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(gui.main_window PROPERTIES TIMEOUT 900 LABELS gui
  ENVIRONMENT "PANELMARK_BIN=${CMAKE_BINARY_DIR}/bin;QT_QPA_PLATFORM=xcb")
