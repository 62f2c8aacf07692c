# Store tests: real SQLite files in /tmp, real helper processes (db_test_writer).
find_package(nlohmann_json 3.10 REQUIRED)
add_executable(db_test_writer db_test_writer.cpp)
target_link_libraries(db_test_writer PRIVATE pm_db)
panelmark_target_defaults(db_test_writer)

panelmark_test(test_db_store SOURCES test_store.cpp LIBS pm_db LABELS db)
panelmark_test(test_db_crash SOURCES test_crash.cpp LIBS pm_db LABELS db TIMEOUT 120)
add_dependencies(test_db_crash db_test_writer)
panelmark_test(test_db_faults SOURCES test_faults.cpp LIBS pm_db LABELS db TIMEOUT 120)
add_dependencies(test_db_faults db_test_writer)
panelmark_test(test_db_archive SOURCES test_archive.cpp LIBS pm_db nlohmann_json::nlohmann_json LABELS db)
add_dependencies(test_db_archive panelmark)
