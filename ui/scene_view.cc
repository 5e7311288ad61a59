#include "ui/scene_view.h"

#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGlyph3DMapper.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkOrientationMarkerWidget.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>
#include <QMouseEvent>
#include <algorithm>
#include <cmath>

#include "ui/colors.h"

namespace skeltrack::ui {
namespace {

// Drawn larger than a real marker (~7 mm radius) so that it reads at a glance.
constexpr double kMarkerRadiusMm = 18.0;
constexpr double kPickRadiusPx = 10.0;
constexpr double kFrustumDepthMm = 350.0;

void AddColor(vtkUnsignedCharArray* colors, const QColor& color) {
  const unsigned char rgb[3] = {static_cast<unsigned char>(color.red()),
                                static_cast<unsigned char>(color.green()),
                                static_cast<unsigned char>(color.blue())};
  colors->InsertNextTypedTuple(rgb);
}

vtkSmartPointer<vtkUnsignedCharArray> NewColors(const char* name) {
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  colors->SetName(name);
  return colors;
}

// A line-set actor whose cells carry their own colours.
struct LineLayer {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;

  void Init(vtkRenderer* renderer, double width) {
    mapper->SetInputData(poly);
    mapper->SetScalarModeToUseCellData();
    mapper->SetColorModeToDirectScalars();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetLineWidth(static_cast<float>(width));
    actor->GetProperty()->SetLighting(false);
    renderer->AddActor(actor);
  }
  void Set(vtkPoints* points, vtkCellArray* lines, vtkUnsignedCharArray* colors) {
    poly->SetPoints(points);
    poly->SetLines(lines);
    poly->GetCellData()->SetScalars(colors);
    poly->Modified();
  }
};

// Points drawn as spheres, coloured per point.
struct GlyphLayer {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkSphereSource> sphere;
  vtkNew<vtkGlyph3DMapper> mapper;
  vtkNew<vtkActor> actor;

  void Init(vtkRenderer* renderer, double radius_mm) {
    sphere->SetRadius(radius_mm);
    sphere->SetThetaResolution(16);
    sphere->SetPhiResolution(12);
    mapper->SetInputData(poly);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->ScalingOff();
    mapper->SetScalarModeToUsePointData();
    mapper->SetColorModeToDirectScalars();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetSpecular(0.3);
    renderer->AddActor(actor);
  }
  void Set(vtkPoints* points, vtkUnsignedCharArray* colors) {
    poly->SetPoints(points);
    poly->GetPointData()->SetScalars(colors);
    poly->Modified();
  }
};

QColor RayColor(RayVisibility visibility) {
  switch (visibility) {
    case RayVisibility::kSeen:
      return QColor(60, 230, 100);
    case RayVisibility::kOccluded:
      return QColor(235, 60, 60);
    case RayVisibility::kFacesAway:
      return QColor(245, 165, 40);
    case RayVisibility::kOutOfView:
      return QColor(85, 85, 95);
    case RayVisibility::kNotSeen:
      return QColor(150, 150, 190);
  }
  return QColor(150, 150, 190);
}

// Cylinders around line segments (vtkTubeFilter, radius per point), one
// colour for the layer.
struct TubeLayer {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkTubeFilter> tube;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;

  void Init(vtkRenderer* renderer, const QColor& color, double opacity) {
    tube->SetInputData(poly);
    tube->SetNumberOfSides(18);
    tube->SetVaryRadiusToVaryRadiusByAbsoluteScalar();
    tube->CappingOn();
    mapper->SetInputConnection(tube->GetOutputPort());
    mapper->ScalarVisibilityOff();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(color.redF(), color.greenF(), color.blueF());
    actor->GetProperty()->SetOpacity(opacity);
    actor->PickableOff();
    actor->VisibilityOff();
    renderer->AddActor(actor);
  }
  // Returns the number of cylinders set.
  int Set(const std::vector<BodyPose::Cylinder>& cylinders,
          const std::vector<int>& segments, bool keep) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    auto radii = vtkSmartPointer<vtkDoubleArray>::New();
    radii->SetName("radius");
    int count = 0;
    for (const BodyPose::Cylinder& c : cylinders) {
      const bool listed =
          std::find(segments.begin(), segments.end(), c.segment) != segments.end();
      if (listed != keep) continue;
      const vtkIdType ids[2] = {points->InsertNextPoint(c.from_in_world.data()),
                                points->InsertNextPoint(c.to_in_world.data())};
      radii->InsertNextValue(c.radius_mm);
      radii->InsertNextValue(c.radius_mm);
      lines->InsertNextCell(2, ids);
      ++count;
    }
    poly->SetPoints(points);
    poly->SetLines(lines);
    poly->GetPointData()->SetScalars(radii);
    poly->Modified();
    actor->SetVisibility(count > 0);
    return count;
  }
};

}  // namespace

struct SceneView::Impl {
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  GlyphLayer markers;
  GlyphLayer truth;
  GlyphLayer selection;  // the selected marker, larger and translucent
  GlyphLayer hits;       // solid hits of occluded rays
  LineLayer trails;
  LineLayer rays;
  LineLayer frusta;
  LineLayer grid;
  // The skeleton: bones as lines, joints as small spheres; body solids as
  // translucent tubes (cylinders), those hit by a ray in a second, red layer;
  // the head as a sphere.
  LineLayer bones;
  GlyphLayer joints;
  TubeLayer solids;
  TubeLayer hit_solids;
  vtkNew<vtkSphereSource> head_source;
  vtkNew<vtkPolyDataMapper> head_mapper;
  vtkNew<vtkActor> head_actor;
  std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> label_actors;
  std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> camera_actors;
  // The ray colours explained, top left, while a marker's rays are drawn.
  std::vector<vtkSmartPointer<vtkTextActor>> legend;
  vtkNew<vtkOrientationMarkerWidget> axes_widget;
  vtkNew<vtkAxesActor> axes;

  std::shared_ptr<const CaptureSnapshot> capture;
  std::shared_ptr<const ResultSnapshot> result;
  std::shared_ptr<const SkeletonMotion> skeleton;
  bool skeleton_visible = true;
  DisplayState state;
  MarkerRays drawn_rays;
  int drawn_bones = 0;
  int drawn_solids = 0;
  int highlighted_solids = 0;
  // Screen-space picking: the labels drawn and where.
  std::vector<int> drawn_labels;
  std::vector<Eigen::Vector3d> drawn_positions;
  QPoint press_point;
  int hovered = -1;
  bool points_mode = false;  // ShowPoints: picks are point indices
  // The clipping range comes from the scene (rig and subject), not from every
  // actor: a point extrapolated kilometres away would otherwise push the near
  // plane beyond the subject and blank the view.
  vtkNew<vtkCallbackCommand> clip_callback;
  bool have_scene_bounds = false;
  double scene_bounds[6] = {0, 0, 0, 0, 0, 0};

  void ClipToScene() {
    if (have_scene_bounds) {
      renderer->ResetCameraClippingRange(scene_bounds);
    } else {
      renderer->ResetCameraClippingRange();
    }
  }

  vtkBillboardTextActor3D* LabelActor(size_t i) {
    while (label_actors.size() <= i) {
      auto actor = vtkSmartPointer<vtkBillboardTextActor3D>::New();
      actor->GetTextProperty()->SetFontSize(13);
      actor->GetTextProperty()->SetBold(true);
      actor->GetTextProperty()->SetShadow(true);
      actor->SetDisplayOffset(10, 6);
      actor->PickableOff();
      renderer->AddActor(actor);
      label_actors.push_back(actor);
    }
    return label_actors[i];
  }
};

SceneView::SceneView(QWidget* parent)
    : QVTKOpenGLNativeWidget(parent), impl_(std::make_unique<Impl>()) {
  // Multisampling makes software GL (Xvfb, remote desktops) several times
  // slower; lines and spheres stay readable without it.
  impl_->window->SetMultiSamples(0);
  setRenderWindow(impl_->window);
  impl_->window->AddRenderer(impl_->renderer);
  impl_->renderer->GradientBackgroundOn();
  impl_->renderer->SetBackground(0.07, 0.075, 0.09);
  impl_->renderer->SetBackground2(0.2, 0.21, 0.25);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  style->AutoAdjustCameraClippingRangeOff();
  impl_->window->GetInteractor()->SetInteractorStyle(style);
  impl_->clip_callback->SetClientData(impl_.get());
  impl_->clip_callback->SetCallback(
      [](vtkObject*, unsigned long, void* client_data, void*) {
        static_cast<Impl*>(client_data)->ClipToScene();
      });
  impl_->renderer->AddObserver(vtkCommand::StartEvent, impl_->clip_callback);

  impl_->grid.Init(impl_->renderer, 1.0);
  impl_->frusta.Init(impl_->renderer, 1.0);
  impl_->trails.Init(impl_->renderer, 2.0);
  impl_->rays.Init(impl_->renderer, 2.0);
  impl_->markers.Init(impl_->renderer, kMarkerRadiusMm);
  impl_->truth.Init(impl_->renderer, 0.45 * kMarkerRadiusMm);
  impl_->truth.actor->GetProperty()->SetOpacity(0.7);
  impl_->selection.Init(impl_->renderer, 2.2 * kMarkerRadiusMm);
  impl_->selection.actor->GetProperty()->SetOpacity(0.35);
  impl_->hits.Init(impl_->renderer, 0.8 * kMarkerRadiusMm);

  impl_->bones.Init(impl_->renderer, 4.0);
  impl_->bones.actor->PickableOff();
  impl_->joints.Init(impl_->renderer, 0.55 * kMarkerRadiusMm);
  impl_->joints.actor->PickableOff();
  impl_->solids.Init(impl_->renderer, QColor(217, 199, 173), 0.28);
  impl_->hit_solids.Init(impl_->renderer, QColor(225, 45, 45), 1.0);
  impl_->head_source->SetThetaResolution(24);
  impl_->head_source->SetPhiResolution(16);
  impl_->head_mapper->SetInputConnection(impl_->head_source->GetOutputPort());
  impl_->head_actor->SetMapper(impl_->head_mapper);
  impl_->head_actor->GetProperty()->SetColor(0.85, 0.78, 0.68);
  impl_->head_actor->GetProperty()->SetOpacity(0.28);
  impl_->head_actor->PickableOff();
  impl_->head_actor->VisibilityOff();
  impl_->renderer->AddActor(impl_->head_actor);

  {
    const std::pair<RayVisibility, const char*> entries[] = {
        {RayVisibility::kSeen, "seen by the camera"},
        {RayVisibility::kOccluded, "occluded by the body (solid hit in red)"},
        {RayVisibility::kFacesAway, "marker faces away"},
        {RayVisibility::kNotSeen, "not seen"},
        {RayVisibility::kOutOfView, "out of the image"}};
    int row = 0;
    for (const auto& [visibility, text] : entries) {
      auto actor = vtkSmartPointer<vtkTextActor>::New();
      actor->SetInput((std::string("\u2014 ") + text).c_str());
      const QColor color = RayColor(visibility);
      actor->GetTextProperty()->SetColor(color.redF(), color.greenF(), color.blueF());
      actor->GetTextProperty()->SetFontSize(13);
      actor->GetTextProperty()->SetBold(true);
      actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
      actor->GetPositionCoordinate()->SetValue(0.01, 0.97 - 0.035 * ++row);
      actor->VisibilityOff();
      actor->PickableOff();
      impl_->renderer->AddViewProp(actor);
      impl_->legend.push_back(actor);
    }
  }
  impl_->axes_widget->SetOrientationMarker(impl_->axes);
  impl_->axes_widget->SetInteractor(impl_->window->GetInteractor());
  impl_->axes_widget->SetViewport(0.0, 0.0, 0.16, 0.22);
  impl_->axes_widget->SetEnabled(1);
  impl_->axes_widget->InteractiveOff();
  setMouseTracking(true);
  setFocusPolicy(Qt::NoFocus);
}

SceneView::~SceneView() = default;

void SceneView::SetCapture(std::shared_ptr<const CaptureSnapshot> capture) {
  impl_->capture = std::move(capture);
  RebuildStatic();
  ResetView();
}

void SceneView::SetResult(std::shared_ptr<const ResultSnapshot> result) {
  impl_->result = std::move(result);
}

int SceneView::DrawnMarkerCount() const {
  return static_cast<int>(impl_->drawn_labels.size());
}

void SceneView::SetSkeleton(std::shared_ptr<const SkeletonMotion> skeleton) {
  impl_->skeleton = std::move(skeleton);
}

void SceneView::SetSkeletonVisible(bool visible) { impl_->skeleton_visible = visible; }

int SceneView::DrawnBoneCount() const { return impl_->drawn_bones; }
int SceneView::DrawnSolidCount() const { return impl_->drawn_solids; }
int SceneView::HighlightedSolidCount() const { return impl_->highlighted_solids; }
const MarkerRays& SceneView::DrawnRays() const { return impl_->drawn_rays; }

void SceneView::DrawBody(const BodyPose* body, const std::vector<int>& hit_segments) {
  Impl& d = *impl_;
  vtkNew<vtkPoints> bone_points;
  vtkNew<vtkCellArray> bone_lines;
  auto bone_colors = NewColors("colors");
  vtkNew<vtkPoints> joint_points;
  auto joint_colors = NewColors("colors");
  d.drawn_bones = 0;
  d.drawn_solids = 0;
  d.highlighted_solids = 0;
  static const std::vector<BodyPose::Cylinder> kNoCylinders;
  const bool show = body != nullptr && d.skeleton_visible;
  if (show) {
    for (const BodyPose::Bone& bone : body->bones) {
      const vtkIdType ids[2] = {bone_points->InsertNextPoint(bone.from_in_world.data()),
                                bone_points->InsertNextPoint(bone.to_in_world.data())};
      bone_lines->InsertNextCell(2, ids);
      AddColor(bone_colors, QColor(240, 226, 200));
      ++d.drawn_bones;
    }
    for (const Eigen::Vector3d& joint : body->joints_in_world) {
      joint_points->InsertNextPoint(joint.data());
      AddColor(joint_colors, QColor(250, 245, 235));
    }
  }
  d.bones.Set(bone_points, bone_lines, bone_colors);
  d.joints.Set(joint_points, joint_colors);
  const auto& cylinders = show ? body->cylinders : kNoCylinders;
  const int plain = d.solids.Set(cylinders, hit_segments, /*keep=*/false);
  const int hit = d.hit_solids.Set(cylinders, hit_segments, /*keep=*/true);
  d.drawn_solids = plain + hit;

  d.highlighted_solids = hit;
  if (show && body->head_center_in_world) {
    const Eigen::Vector3d& head = *body->head_center_in_world;
    d.head_source->SetCenter(head.x(), head.y(), head.z());
    d.head_source->SetRadius(body->head_radius_mm);
    const bool head_hit = std::find(hit_segments.begin(), hit_segments.end(),
                                    body->head_segment) != hit_segments.end();
    if (head_hit) {
      d.head_actor->GetProperty()->SetColor(0.92, 0.24, 0.24);
      d.head_actor->GetProperty()->SetOpacity(1.0);
      ++d.highlighted_solids;
    } else {
      d.head_actor->GetProperty()->SetColor(0.85, 0.78, 0.68);
      d.head_actor->GetProperty()->SetOpacity(0.28);
    }
    d.head_actor->VisibilityOn();
    ++d.drawn_solids;
  } else {
    d.head_actor->VisibilityOff();
  }
}

void SceneView::RebuildStatic() {
  Impl& d = *impl_;
  for (auto& actor : d.camera_actors) d.renderer->RemoveActor(actor);
  d.camera_actors.clear();
  d.have_scene_bounds = false;
  if (!d.capture) return;
  const Capture& capture = d.capture->capture;
  const SceneFrame& scene = d.capture->scene;
  {
    const double r = std::max(scene.radius_mm, 2.0 * scene.subject_radius_mm) + 1000.0;
    for (int a = 0; a < 3; ++a) {
      d.scene_bounds[2 * a] = scene.center_in_world[a] - r;
      d.scene_bounds[2 * a + 1] = scene.center_in_world[a] + r;
    }
    d.have_scene_bounds = true;
  }

  // Floor grid: 500 mm squares over the rig's footprint.
  {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    auto colors = NewColors("colors");
    const Eigen::Vector3d up = scene.up_in_world;
    Eigen::Vector3d u = up.unitOrthogonal();
    Eigen::Vector3d v = up.cross(u);
    // Prefer grid axes along world axes when up is an axis.
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(up[axis]) < 0.5) {
        u = Eigen::Vector3d::Unit(axis);
        v = up.cross(u).normalized();
        break;
      }
    }
    const Eigen::Vector3d center = scene.center_in_world -
                                   scene.center_in_world.dot(up) * up +
                                   scene.floor_height_mm * up;
    constexpr double kSpacingMm = 500.0;
    const int half =
        std::max(4, static_cast<int>(std::ceil(scene.radius_mm / kSpacingMm)));
    const Eigen::Vector3d& origin = center;  // the grid is centred on the subject
    for (int i = -half; i <= half; ++i) {
      const QColor color = i == 0 ? QColor(110, 115, 135) : QColor(62, 65, 78);
      for (int dir = 0; dir < 2; ++dir) {
        const Eigen::Vector3d a = dir == 0 ? u : v;
        const Eigen::Vector3d b = dir == 0 ? v : u;
        const Eigen::Vector3d p0 = origin + i * kSpacingMm * a - half * kSpacingMm * b;
        const Eigen::Vector3d p1 = origin + i * kSpacingMm * a + half * kSpacingMm * b;
        const vtkIdType id0 = points->InsertNextPoint(p0.data());
        const vtkIdType id1 = points->InsertNextPoint(p1.data());
        const vtkIdType ids[2] = {id0, id1};
        lines->InsertNextCell(2, ids);
        AddColor(colors, color);
      }
    }
    d.grid.Set(points, lines, colors);
  }
  // Camera frusta and names.
  {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    auto colors = NewColors("colors");
    for (int c = 0; c < capture.NumCameras(); ++c) {
      const Camera& camera = capture.cameras[c];
      const Eigen::Vector3d center = camera.CenterInWorld();
      const Eigen::Vector3d axis =
          camera.cam_from_world_rotation.transpose() * Eigen::Vector3d::UnitZ();
      const vtkIdType id_center = points->InsertNextPoint(center.data());
      vtkIdType corners[4];
      const double w = camera.width_px - 0.5;
      const double h = camera.height_px - 0.5;
      const Eigen::Vector2d pixels[4] = {{-0.5, -0.5}, {w, -0.5}, {w, h}, {-0.5, h}};
      for (int k = 0; k < 4; ++k) {
        const Ray3 ray = camera.BackProject(pixels[k]);
        const double s =
            kFrustumDepthMm / std::max(1e-6, ray.direction_in_world.dot(axis));
        const Eigen::Vector3d corner = ray.origin_in_world + s * ray.direction_in_world;
        corners[k] = points->InsertNextPoint(corner.data());
      }
      for (int k = 0; k < 4; ++k) {
        const vtkIdType spoke[2] = {id_center, corners[k]};
        lines->InsertNextCell(2, spoke);
        AddColor(colors, QColor(120, 180, 255));
        const vtkIdType edge[2] = {corners[k], corners[(k + 1) % 4]};
        lines->InsertNextCell(2, edge);
        AddColor(colors, QColor(120, 180, 255));
      }
      // The image's top edge marked, so the camera's roll reads at a glance.
      const Eigen::Vector3d top_mid =
          0.5 * (Eigen::Vector3d(points->GetPoint(corners[0])) +
                 Eigen::Vector3d(points->GetPoint(corners[1])));
      const Eigen::Vector3d tip =
          top_mid +
          0.25 * kFrustumDepthMm *
              (-camera.cam_from_world_rotation.transpose() * Eigen::Vector3d::UnitY());
      const vtkIdType id_tip = points->InsertNextPoint(tip.data());
      const vtkIdType tri0[2] = {corners[0], id_tip};
      const vtkIdType tri1[2] = {corners[1], id_tip};
      lines->InsertNextCell(2, tri0);
      AddColor(colors, QColor(120, 180, 255));
      lines->InsertNextCell(2, tri1);
      AddColor(colors, QColor(120, 180, 255));

      auto text = vtkSmartPointer<vtkBillboardTextActor3D>::New();
      text->SetInput(camera.name.c_str());
      text->SetPosition(center.x(), center.y(), center.z());
      text->GetTextProperty()->SetFontSize(12);
      text->GetTextProperty()->SetColor(0.6, 0.75, 1.0);
      text->SetDisplayOffset(6, 6);
      text->PickableOff();
      d.renderer->AddActor(text);
      d.camera_actors.push_back(text);
    }
    d.frusta.Set(points, lines, colors);
  }
}

void SceneView::ResetView() {
  Impl& d = *impl_;
  vtkCamera* camera = d.renderer->GetActiveCamera();
  if (!d.capture) {
    d.renderer->ResetCamera();
    renderWindow()->Render();
    return;
  }
  const SceneFrame& scene = d.capture->scene;
  const Eigen::Vector3d up = scene.up_in_world;
  Eigen::Vector3d focal = scene.center_in_world;
  // Look from the side of the first camera, a little above the subject.
  Eigen::Vector3d horizontal = Eigen::Vector3d::UnitX();
  if (d.capture->capture.NumCameras() > 0) {
    horizontal = d.capture->capture.cameras[0].CenterInWorld() - focal;
  }
  horizontal -= horizontal.dot(up) * up;
  if (horizontal.norm() < 1e-6) horizontal = up.unitOrthogonal();
  horizontal.normalize();
  const Eigen::Vector3d side = up.cross(horizontal).normalized();
  const Eigen::Vector3d direction =
      (horizontal * std::cos(0.5) + side * std::sin(0.5)).normalized() * std::cos(0.35) +
      up * std::sin(0.35);
  const double distance = std::max(1800.0, 3.2 * scene.subject_radius_mm);
  const Eigen::Vector3d eye = focal + distance * direction;
  camera->SetFocalPoint(focal.data());
  camera->SetPosition(eye.data());
  camera->SetViewUp(up.data());
  camera->SetViewAngle(40.0);
  d.ClipToScene();
  renderWindow()->Render();
}

void SceneView::ShowFrame(const DisplayState& state,
                          std::shared_ptr<const BodyPose> body) {
  Impl& d = *impl_;
  d.state = state;
  d.points_mode = false;
  d.drawn_labels.clear();
  d.drawn_positions.clear();
  const TrackResult* track = d.result ? d.result->result.get() : nullptr;
  const int frame = state.frame;
  const bool have_frame = track != nullptr && frame >= 0 && frame < track->num_frames;

  // Markers.
  {
    vtkNew<vtkPoints> points;
    auto colors = NewColors("colors");
    if (have_frame) {
      for (int l = 0; l < track->NumLabels(); ++l) {
        const LabelledPoint& p = track->At(frame, l);
        if (p.source == MarkerSource::kMissing) continue;
        points->InsertNextPoint(p.position_mm.data());
        AddColor(colors, state.color_by_source ? SourceColor(p.source) : LabelColor(l));
        d.drawn_labels.push_back(l);
        d.drawn_positions.push_back(p.position_mm);
      }
    }
    d.markers.Set(points, colors);
  }
  // Truth overlay.
  {
    vtkNew<vtkPoints> points;
    auto colors = NewColors("colors");
    const MarkerTrajectories* truth =
        d.capture && d.capture->truth ? &*d.capture->truth : nullptr;
    if (state.show_truth && truth != nullptr && frame >= 0 && frame < truth->num_frames) {
      for (int m = 0; m < truth->NumMarkers(); ++m) {
        if (!truth->Valid(frame, m)) continue;
        points->InsertNextPoint(truth->Position(frame, m).data());
        AddColor(colors, QColor(255, 255, 255));
        if (track == nullptr) {
          // Without a result, truth markers are what can be picked.
          d.drawn_labels.push_back(-1 - m);
          d.drawn_positions.push_back(truth->Position(frame, m));
        }
      }
    }
    d.truth.Set(points, colors);
  }
  // Trails: the last few frames of every marker.
  {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> lines;
    auto colors = NewColors("colors");
    if (have_frame && state.trail_frames > 0) {
      const int first = std::max(0, frame - state.trail_frames);
      for (int l = 0; l < track->NumLabels(); ++l) {
        const QColor color = LabelColor(l);
        for (int f = first; f < frame; ++f) {
          const LabelledPoint& a = track->At(f, l);
          const LabelledPoint& b = track->At(f + 1, l);
          if (a.source == MarkerSource::kMissing || b.source == MarkerSource::kMissing)
            continue;
          const vtkIdType ids[2] = {points->InsertNextPoint(a.position_mm.data()),
                                    points->InsertNextPoint(b.position_mm.data())};
          lines->InsertNextCell(2, ids);
          AddColor(colors, state.color_by_source ? SourceColor(b.source) : color);
        }
      }
    }
    d.trails.Set(points, lines, colors);
  }
  // The selected marker: highlight and its rays to every camera.
  {
    vtkNew<vtkPoints> sel_points;
    auto sel_colors = NewColors("colors");
    vtkNew<vtkPoints> ray_points;
    vtkNew<vtkCellArray> ray_lines;
    auto ray_colors = NewColors("colors");
    vtkNew<vtkPoints> hit_points;
    auto hit_colors = NewColors("colors");
    const int label = state.selected_label;
    MarkerRays rays;
    if (have_frame && label >= 0 && label < track->NumLabels() &&
        track->At(frame, label).source != MarkerSource::kMissing && d.capture) {
      const LabelledPoint& p = track->At(frame, label);
      sel_points->InsertNextPoint(p.position_mm.data());
      AddColor(sel_colors, QColor(255, 255, 255));
      rays = ClassifyMarkerRays(*d.capture, *d.result, frame, label, d.skeleton.get());
      for (int c = 0; c < d.capture->capture.NumCameras(); ++c) {
        const QColor color = RayColor(rays.visibility[c]);
        const Eigen::Vector3d center = d.capture->capture.cameras[c].CenterInWorld();
        const vtkIdType ids[2] = {ray_points->InsertNextPoint(p.position_mm.data()),
                                  ray_points->InsertNextPoint(center.data())};
        ray_lines->InsertNextCell(2, ids);
        AddColor(ray_colors, color);
        if (rays.solid_hit_in_world[c]) {
          hit_points->InsertNextPoint(rays.solid_hit_in_world[c]->data());
          AddColor(hit_colors, QColor(255, 230, 0));
        }
      }
    }
    d.selection.Set(sel_points, sel_colors);
    d.rays.Set(ray_points, ray_lines, ray_colors);
    d.hits.Set(hit_points, hit_colors);
    d.drawn_rays = std::move(rays);
    for (auto& actor : d.legend) actor->SetVisibility(!d.drawn_rays.visibility.empty());
  }
  // Labels: selected, hovered, or all.
  {
    size_t used = 0;
    for (size_t i = 0; i < d.drawn_labels.size(); ++i) {
      const int l = d.drawn_labels[i];
      if (l < 0) continue;
      const bool show =
          state.show_all_labels || l == state.selected_label || l == state.hovered_label;
      if (!show) continue;
      vtkBillboardTextActor3D* actor = d.LabelActor(used++);
      actor->SetInput(track->labels[l].c_str());
      const Eigen::Vector3d& at = d.drawn_positions[i];
      actor->SetPosition(at.x(), at.y(), at.z());
      const QColor color = l == state.selected_label ? QColor(Qt::white) : LabelColor(l);
      actor->GetTextProperty()->SetColor(color.redF(), color.greenF(), color.blueF());
      actor->GetTextProperty()->SetFontSize(state.show_all_labels ? 11 : 14);
      actor->VisibilityOn();
    }
    for (size_t i = used; i < d.label_actors.size(); ++i)
      d.label_actors[i]->VisibilityOff();
  }
  // Skeleton: the given body, else the fitted posture of this frame.
  if (!body && d.skeleton) body = d.skeleton->BodyAt(frame);
  std::vector<int> hit_segments;
  for (int segment : d.drawn_rays.hit_segment) {
    if (segment >= 0) hit_segments.push_back(segment);
  }
  DrawBody(body.get(), hit_segments);
  d.ClipToScene();
  renderWindow()->Render();
}

void SceneView::ShowPoints(const PointsLayer& layer,
                           std::shared_ptr<const BodyPose> body) {
  Impl& d = *impl_;
  d.points_mode = true;
  d.drawn_labels.clear();
  d.drawn_positions.clear();
  vtkNew<vtkPoints> points;
  auto colors = NewColors("colors");
  vtkNew<vtkPoints> sel_points;
  auto sel_colors = NewColors("colors");
  size_t used = 0;
  for (size_t i = 0; i < layer.positions_mm.size(); ++i) {
    const Eigen::Vector3d& p = layer.positions_mm[i];
    points->InsertNextPoint(p.data());
    AddColor(colors, i < layer.colors.size() ? layer.colors[i] : QColor(Qt::white));
    d.drawn_labels.push_back(static_cast<int>(i));
    d.drawn_positions.push_back(p);
    if (static_cast<int>(i) == layer.highlighted) {
      sel_points->InsertNextPoint(p.data());
      AddColor(sel_colors, QColor(Qt::white));
    }
    if (i < layer.texts.size() && !layer.texts[i].empty()) {
      vtkBillboardTextActor3D* actor = d.LabelActor(used++);
      actor->SetInput(layer.texts[i].c_str());
      actor->SetPosition(p.x(), p.y(), p.z());
      const QColor c = i < layer.colors.size() ? layer.colors[i] : QColor(Qt::white);
      actor->GetTextProperty()->SetColor(c.redF(), c.greenF(), c.blueF());
      actor->GetTextProperty()->SetFontSize(12);
      actor->VisibilityOn();
    }
  }
  for (size_t i = used; i < d.label_actors.size(); ++i)
    d.label_actors[i]->VisibilityOff();
  d.markers.Set(points, colors);
  d.selection.Set(sel_points, sel_colors);
  vtkNew<vtkPoints> empty;
  vtkNew<vtkCellArray> no_lines;
  auto no_colors = NewColors("colors");
  d.trails.Set(empty, no_lines, no_colors);
  d.rays.Set(empty, no_lines, no_colors);
  d.truth.Set(empty, no_colors);
  d.hits.Set(empty, no_colors);
  d.drawn_rays = MarkerRays{};
  for (auto& actor : d.legend) actor->VisibilityOff();
  DrawBody(body.get(), {});
  d.ClipToScene();
  renderWindow()->Render();
}

int SceneView::LabelAt(const QPoint& point) const {
  const Impl& d = *impl_;
  const double ratio = devicePixelRatioF();
  const int* size = d.window->GetSize();
  const double x = point.x() * ratio;
  const double y = size[1] - point.y() * ratio;
  int best = -1;
  double best_d = kPickRadiusPx * ratio;
  double best_depth = 1e300;
  for (size_t i = 0; i < d.drawn_positions.size(); ++i) {
    double display[3];
    d.renderer->SetWorldPoint(d.drawn_positions[i].x(), d.drawn_positions[i].y(),
                              d.drawn_positions[i].z(), 1.0);
    d.renderer->WorldToDisplay();
    d.renderer->GetDisplayPoint(display);
    const double dist = std::hypot(display[0] - x, display[1] - y);
    // Among markers under the cursor the nearest to the eye wins.
    if (dist < best_d || (dist < kPickRadiusPx * ratio && display[2] < best_depth &&
                          best >= 0 && std::abs(dist - best_d) < 2.0)) {
      best_d = dist;
      best_depth = display[2];
      best = d.drawn_labels[i];
    }
  }
  return best;
}

bool SceneView::event(QEvent* event) {
  switch (event->type()) {
    case QEvent::KeyPress:
    case QEvent::KeyRelease:
    case QEvent::ShortcutOverride:
      // Keys belong to the studio's shortcuts (space, arrows, N/P, ctrl+Z),
      // not to VTK's interactor style (whose 'e'/'q' would quit, 'w' wireframe).
      return QWidget::event(event);
    case QEvent::MouseButtonPress: {
      impl_->press_point = static_cast<QMouseEvent*>(event)->pos();
      break;
    }
    case QEvent::MouseButtonRelease: {
      auto* mouse = static_cast<QMouseEvent*>(event);
      const QPoint delta = mouse->pos() - impl_->press_point;
      if (mouse->button() == Qt::LeftButton && delta.manhattanLength() < 4) {
        if (impl_->points_mode) {
          emit PointPicked(LabelAt(mouse->pos()));
        } else {
          emit MarkerPicked(LabelAt(mouse->pos()));
        }
      }
      break;
    }
    case QEvent::MouseMove: {
      auto* mouse = static_cast<QMouseEvent*>(event);
      if (mouse->buttons() == Qt::NoButton && !impl_->points_mode) {
        const int label = LabelAt(mouse->pos());
        if (label != impl_->hovered) {
          impl_->hovered = label;
          emit MarkerHovered(label);
        }
      }
      break;
    }
    default:
      break;
  }
  return QVTKOpenGLNativeWidget::event(event);
}

}  // namespace skeltrack::ui
