panelmark_test(test_dataset
  SOURCES test_dataset.cpp
  LIBS pm_engine
  LABELS engine)
