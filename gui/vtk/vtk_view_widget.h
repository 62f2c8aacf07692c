#pragma once
// A Qt6 QOpenGLWidget that hosts a VTK render window. Debian's VTK Qt module is built for Qt5,
// so this is our own bridge (see ../shared/notes/qt6-vtk-bridge.md for why each step exists).

#include <QOpenGLWidget>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkRenderer;
class vtkObject;

namespace pm {
namespace gui {

class VtkViewWidget : public QOpenGLWidget {
  Q_OBJECT
 public:
  explicit VtkViewWidget(QWidget* parent = nullptr);
  ~VtkViewWidget() override;

  vtkRenderer* renderer() const;
  vtkGenericOpenGLRenderWindow* renderWindow() const;
  // Sets the default surface format VTK needs; call before the QApplication is created.
  static void setDefaultSurfaceFormat();

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  void releaseVtkResources();
  void forwardMouse(QMouseEvent* e, unsigned long vtk_event);
  static void onVtkEvent(vtkObject* caller, unsigned long event, void* client, void* call);

  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  QMetaObject::Connection context_cleanup_;
};

}  // namespace gui
}  // namespace pm
