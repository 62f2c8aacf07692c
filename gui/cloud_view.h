#pragma once
// 3D view of a run: the MF cloud of the current frame, each MF's trajectory, and the camera
// frame (CamR at the origin), drawn with VTK through our Qt6 bridge.

#include <vector>

#include "engine/geometry/types.h"
#include "gui/vtk/vtk_view_widget.h"

class vtkActor;
class vtkPolyData;

namespace pm {
namespace gui {

class CloudView : public VtkViewWidget {
  Q_OBJECT
 public:
  explicit CloudView(QWidget* parent = nullptr);
  ~CloudView() override;
  // Shows `trajectory` (one MF cloud per frame, CamR metres); the last cloud is highlighted.
  void setTrajectory(const std::vector<Points3>& trajectory);
  int pointCount() const;  // points of the highlighted cloud, for tests

 private:
  vtkPolyData* current_ = nullptr;
  vtkPolyData* paths_ = nullptr;
  bool camera_set_ = false;
};

}  // namespace gui
}  // namespace pm
