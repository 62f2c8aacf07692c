// panelmark-gui: the station's desktop application.

#include <QApplication>
#include <QCommandLineParser>
#include <QLibraryInfo>
#include <QLocale>
#include <QTimer>
#include <QTranslator>

#include "engine/core/version.h"
#include "gui/main_window.h"
#include "gui/vtk/vtk_view_widget.h"

int main(int argc, char** argv) {
  pm::gui::VtkViewWidget::setDefaultSurfaceFormat();  // before the QApplication (VTK needs 3.2 core)
  QApplication app(argc, argv);
  QApplication::setApplicationName("panelmark-gui");
  QApplication::setApplicationVersion(pm::kVersion);

  QCommandLineParser cli;
  cli.setApplicationDescription("Panelmark: stereo tracking of car panels and robotic defect marking.");
  cli.addHelpOption();
  cli.addVersionOption();
  QCommandLineOption store({"s", "store"}, "Station store folder.", "DIR");
  QCommandLineOption dataset({"d", "dataset"}, "Recording (dataset folder) to track.", "DIR");
  QCommandLineOption panel({"p", "panel-type"}, "Panel type to select.", "NAME");
  QCommandLineOption start("start", "Start tracking at once.");
  QCommandLineOption shot("screenshot", "After the run, save a screenshot of the window and quit.", "PNG");
  QCommandLineOption lang("lang", "User-interface language: en, fr or de (default: the system's).", "CODE");
  cli.addOptions({store, dataset, panel, start, shot, lang});
  cli.process(app);

  QTranslator translator;
  const QString code = cli.isSet(lang) ? cli.value(lang) : QLocale::system().name().left(2);
  if (code != "en" && translator.load(":/i18n/panelmark_" + code)) app.installTranslator(&translator);

  pm::gui::MainWindow window;
  if (cli.isSet(store)) window.setStore(cli.value(store));
  if (cli.isSet(dataset)) window.setDataset(cli.value(dataset));
  if (cli.isSet(panel)) window.setPanelType(cli.value(panel));
  window.show();
  if (cli.isSet(shot)) {
    const QString path = cli.value(shot);
    QObject::connect(&window, &pm::gui::MainWindow::runFinished, &app, [&window, path] {
      QTimer::singleShot(300, &window, [&window, path] {
        window.grab().save(path);
        QApplication::quit();
      });
    });
  }
  if (cli.isSet(start)) QTimer::singleShot(0, &window, &pm::gui::MainWindow::startTracking);
  return app.exec();
}
