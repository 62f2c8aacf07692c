# The Qt6 desktop application. Debian's VTK Qt module is built for Qt5, so VTK is hosted by our
# own QOpenGLWidget bridge (vtk/vtk_view_widget.*), never by VTK's own (Qt5) widget.
# Qt6 and VTK are found in the top-level CMakeLists.txt (the GUI tests need them too).

set(CMAKE_AUTOMOC ON)

set(PM_GUI_SOURCES
  camera_view.cpp
  cloud_view.cpp
  main_window.cpp
  tracking_worker.cpp
  vtk/vtk_view_widget.cpp
)
add_library(pm_gui STATIC ${PM_GUI_SOURCES})
target_include_directories(pm_gui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pm_gui PUBLIC pm_station pm_engine pm_db
  Qt6::Widgets Qt6::OpenGLWidgets Qt6::Charts ${VTK_LIBRARIES})
panelmark_target_defaults(pm_gui)
# VTK's headers are not -Wpedantic clean.
target_include_directories(pm_gui SYSTEM PUBLIC ${VTK_INCLUDE_DIRS})
vtk_module_autoinit(TARGETS pm_gui MODULES ${VTK_LIBRARIES})

add_executable(panelmark-gui main.cpp)
target_link_libraries(panelmark-gui PRIVATE pm_gui)
panelmark_target_defaults(panelmark-gui)

qt_add_translations(panelmark-gui
  TS_FILES
    ${PROJECT_SOURCE_DIR}/translations/panelmark_fr.ts
    ${PROJECT_SOURCE_DIR}/translations/panelmark_de.ts
  SOURCES ${PM_GUI_SOURCES} main.cpp
  RESOURCE_PREFIX /i18n
  LUPDATE_OPTIONS -no-obsolete)
