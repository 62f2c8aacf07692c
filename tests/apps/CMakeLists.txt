panelmark_test(test_cli
  SOURCES test_cli.cpp
  LIBS pm_engine
  LABELS cli)
add_dependencies(test_cli panelmark)
