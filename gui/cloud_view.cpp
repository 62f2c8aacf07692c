#include "gui/cloud_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyLine.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkVertexGlyphFilter.h>

namespace pm {
namespace gui {

CloudView::CloudView(QWidget* parent) : VtkViewWidget(parent) {
  current_ = vtkPolyData::New();
  paths_ = vtkPolyData::New();
  vtkNew<vtkVertexGlyphFilter> glyphs;
  glyphs->SetInputData(current_);
  vtkNew<vtkPolyDataMapper> point_mapper;
  point_mapper->SetInputConnection(glyphs->GetOutputPort());
  vtkNew<vtkActor> points;
  points->SetMapper(point_mapper);
  points->GetProperty()->SetPointSize(9);
  points->GetProperty()->SetRenderPointsAsSpheres(true);
  points->GetProperty()->SetColor(0.2, 0.9, 0.3);
  vtkNew<vtkPolyDataMapper> path_mapper;
  path_mapper->SetInputData(paths_);
  vtkNew<vtkActor> paths;
  paths->SetMapper(path_mapper);
  paths->GetProperty()->SetColor(0.9, 0.75, 0.2);
  paths->GetProperty()->SetLineWidth(2);
  vtkNew<vtkAxesActor> axes;  // CamR, the world frame: 20 cm axes
  axes->SetTotalLength(0.2, 0.2, 0.2);
  axes->SetAxisLabels(false);
  renderer()->AddActor(points);
  renderer()->AddActor(paths);
  renderer()->AddActor(axes);
  renderer()->SetBackground(0.12, 0.12, 0.14);
}

CloudView::~CloudView() {
  current_->Delete();
  paths_->Delete();
}

int CloudView::pointCount() const { return static_cast<int>(current_->GetNumberOfPoints()); }

void CloudView::setTrajectory(const std::vector<Points3>& trajectory) {
  vtkNew<vtkPoints> cur;
  if (!trajectory.empty())
    for (long i = 0; i < trajectory.back().cols(); ++i)
      if (trajectory.back().col(i).allFinite())
        cur->InsertNextPoint(trajectory.back().col(i).data());
  current_->SetPoints(cur);
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> lines;
  const long mfs = trajectory.empty() ? 0 : trajectory.front().cols();
  for (long m = 0; m < mfs; ++m) {
    std::vector<vtkIdType> ids;
    for (const auto& cloud : trajectory)
      if (m < cloud.cols() && cloud.col(m).allFinite()) ids.push_back(pts->InsertNextPoint(cloud.col(m).data()));
    if (ids.size() >= 2) lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  }
  paths_->SetPoints(pts);
  paths_->SetLines(lines);
  current_->Modified();
  paths_->Modified();
  if (!camera_set_ && cur->GetNumberOfPoints() > 0) {
    // Look at the panel from behind the stereo pair, slightly above: CamR's Y points down.
    vtkCamera* cam = renderer()->GetActiveCamera();
    double b[6];
    current_->GetBounds(b);
    const double cx = (b[0] + b[1]) / 2, cy = (b[2] + b[3]) / 2, cz = (b[4] + b[5]) / 2;
    cam->SetFocalPoint(cx, cy, cz);
    cam->SetPosition(cx - 0.8, cy - 1.2, cz - 3.0);
    cam->SetViewUp(0, -1, 0);
    // Frame the panel, not the CamR axes 3 m away.
    b[0] -= 0.1; b[1] += 0.1; b[2] -= 0.1; b[3] += 0.1; b[4] -= 0.1; b[5] += 0.1;
    renderer()->ResetCamera(b);
    camera_set_ = true;
  }
  update();
}

}  // namespace gui
}  // namespace pm
