#include "gui/vtk/vtk_view_widget.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QSurfaceFormat>
#include <QWheelEvent>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>

namespace pm {
namespace gui {

void VtkViewWidget::setDefaultSurfaceFormat() {
  QSurfaceFormat fmt;
  fmt.setRenderableType(QSurfaceFormat::OpenGL);
  fmt.setVersion(3, 2);
  fmt.setProfile(QSurfaceFormat::CoreProfile);
  fmt.setDepthBufferSize(24);
  fmt.setStencilBufferSize(8);
  fmt.setAlphaBufferSize(8);
  fmt.setSamples(0);
  QSurfaceFormat::setDefaultFormat(fmt);
}

VtkViewWidget::VtkViewWidget(QWidget* parent) : QOpenGLWidget(parent) {
  window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  window_->AddRenderer(renderer_);
  window_->SetReadyForRendering(false);  // until initializeGL gives VTK a context
  window_->SetFrameBlitModeToNoBlit();   // we blit into Qt's framebuffer ourselves
  window_->SetMultiSamples(0);
  interactor_->SetRenderWindow(window_);
  interactor_->EnableRenderOff();  // Qt decides when to paint
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  interactor_->SetInteractorStyle(style);

  vtkNew<vtkCallbackCommand> cb;
  cb->SetCallback(&VtkViewWidget::onVtkEvent);
  cb->SetClientData(this);
  for (unsigned long ev : {vtkCommand::WindowMakeCurrentEvent, vtkCommand::WindowIsCurrentEvent,
                           vtkCommand::WindowFrameEvent, vtkCommand::WindowIsDirectEvent,
                           vtkCommand::WindowSupportsOpenGLEvent})
    window_->AddObserver(ev, cb);
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(160, 120);
}

VtkViewWidget::~VtkViewWidget() {
  // Free VTK's GL objects while our context can still be made current, then detach.
  if (context()) {
    makeCurrent();
    releaseVtkResources();
    doneCurrent();
  }
  disconnect(context_cleanup_);
}

vtkRenderer* VtkViewWidget::renderer() const { return renderer_; }
vtkGenericOpenGLRenderWindow* VtkViewWidget::renderWindow() const { return window_; }

void VtkViewWidget::onVtkEvent(vtkObject*, unsigned long event, void* client, void* call) {
  auto* self = static_cast<VtkViewWidget*>(client);
  QOpenGLContext* ctx = self->context();
  switch (event) {
    case vtkCommand::WindowMakeCurrentEvent:
      // Not QOpenGLWidget::makeCurrent(): that also binds Qt's FBO behind VTK's state cache.
      if (ctx) ctx->makeCurrent(ctx->surface());
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(call) = ctx && QOpenGLContext::currentContext() == ctx;
      break;
    case vtkCommand::WindowFrameEvent:
      break;  // painting happens in paintGL
    case vtkCommand::WindowIsDirectEvent:
    case vtkCommand::WindowSupportsOpenGLEvent:
      *static_cast<int*>(call) = 1;
      break;
    default:
      break;
  }
}

void VtkViewWidget::initializeGL() {
  context_cleanup_ = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this,
                             [this] { releaseVtkResources(); }, Qt::DirectConnection);
  window_->SetOwnContext(false);
  window_->SetReadyForRendering(true);
  window_->OpenGLInitContext();
  if (auto* state = window_->GetState()) state->Reset();
}

void VtkViewWidget::releaseVtkResources() {
  if (!window_) return;
  window_->SetReadyForRendering(false);
  window_->Finalize();
}

void VtkViewWidget::paintGL() {
  const qreal dpr = devicePixelRatioF();
  const int w = static_cast<int>(width() * dpr), h = static_cast<int>(height() * dpr);
  window_->SetDPI(static_cast<int>(72 * dpr));
  window_->SetSize(w, h);
  interactor_->SetSize(w, h);
  vtkOpenGLState* state = window_->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);  // Qt leaves GL_LESS; VTK expects LEQUAL
  window_->Render();
  // Blit VTK's display framebuffer into Qt's framebuffer, then force alpha to 1: VTK's
  // background alpha is 0, and a grabbed image would come out transparent.
  QOpenGLExtraFunctions* f = context()->extraFunctions();
  state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  const GLenum attachment = GL_COLOR_ATTACHMENT0;
  f->glDrawBuffers(1, &attachment);
  window_->GetDisplayFramebuffer()->Bind(GL_READ_FRAMEBUFFER);
  window_->GetDisplayFramebuffer()->ActivateReadBuffer(0);
  f->glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  state->vtkglBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
  state->vtkglColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  state->vtkglClearColor(0.0, 0.0, 0.0, 1.0);
  state->vtkglClear(GL_COLOR_BUFFER_BIT);
  state->vtkglColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  state->Pop();
}

void VtkViewWidget::forwardMouse(QMouseEvent* e, unsigned long vtk_event) {
  const qreal dpr = devicePixelRatioF();
  const QPointF p = e->position() * dpr;
  interactor_->SetEventInformationFlipY(static_cast<int>(p.x()), static_cast<int>(p.y()),
                                        (e->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                        (e->modifiers() & Qt::ShiftModifier) ? 1 : 0);
  interactor_->InvokeEvent(vtk_event, e);
  update();
}

void VtkViewWidget::mousePressEvent(QMouseEvent* e) {
  switch (e->button()) {
    case Qt::LeftButton: forwardMouse(e, vtkCommand::LeftButtonPressEvent); break;
    case Qt::MiddleButton: forwardMouse(e, vtkCommand::MiddleButtonPressEvent); break;
    case Qt::RightButton: forwardMouse(e, vtkCommand::RightButtonPressEvent); break;
    default: break;
  }
}

void VtkViewWidget::mouseReleaseEvent(QMouseEvent* e) {
  switch (e->button()) {
    case Qt::LeftButton: forwardMouse(e, vtkCommand::LeftButtonReleaseEvent); break;
    case Qt::MiddleButton: forwardMouse(e, vtkCommand::MiddleButtonReleaseEvent); break;
    case Qt::RightButton: forwardMouse(e, vtkCommand::RightButtonReleaseEvent); break;
    default: break;
  }
}

void VtkViewWidget::mouseMoveEvent(QMouseEvent* e) { forwardMouse(e, vtkCommand::MouseMoveEvent); }

void VtkViewWidget::wheelEvent(QWheelEvent* e) {
  const qreal dpr = devicePixelRatioF();
  const QPointF p = e->position() * dpr;
  interactor_->SetEventInformationFlipY(static_cast<int>(p.x()), static_cast<int>(p.y()));
  interactor_->InvokeEvent(e->angleDelta().y() > 0 ? vtkCommand::MouseWheelForwardEvent
                                                   : vtkCommand::MouseWheelBackwardEvent,
                           e);
  update();
}

}  // namespace gui
}  // namespace pm
