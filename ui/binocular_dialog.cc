#include "ui/binocular_dialog.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>
#include <cmath>

#include "core/reconstruction/frame_observations.h"
#include "ui/camera_view.h"

namespace skeltrack::ui {
namespace {

// Half-width of the band searched for other candidates, px (the engine's
// default epipolar band is 2 px; a person looks a little wider).
constexpr double kCandidateBandPx = 4.0;
constexpr double kCropHalfPx = 90.0;

double DistanceToPolyline(const Eigen::Vector2d& p,
                          const std::vector<Eigen::Vector2d>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d a = line[i - 1];
    const Eigen::Vector2d ab = line[i] - a;
    const double t =
        std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace

BinocularDialog::BinocularDialog(std::shared_ptr<const CaptureSnapshot> capture,
                                 LabellingModel* model, QWidget* parent)
    : QDialog(parent), capture_(std::move(capture)), model_(model) {
  setWindowTitle(QStringLiteral("Confirm binocular matches"));
  resize(1000, 560);
  for (int p = 0; p < model_->NumPoints(); ++p) {
    if (model_->points().points[p].origin == PointOrigin::kBinocular &&
        model_->points().points[p].NumCameras() == 2) {
      points_.push_back(p);
    }
  }
  auto* layout = new QVBoxLayout(this);
  views_layout_ = new QHBoxLayout;
  layout->addLayout(views_layout_, 1);
  info_ = new QLabel(this);
  info_->setWordWrap(true);
  layout->addWidget(info_);
  auto* buttons = new QHBoxLayout;
  auto* accept = new QPushButton(QStringLiteral("&Accept"), this);
  auto* reject = new QPushButton(QStringLiteral("&Reject"), this);
  auto* other = new QPushButton(QStringLiteral("&Other candidate"), this);
  auto* previous = new QPushButton(QStringLiteral("&Previous"), this);
  auto* close = new QPushButton(QStringLiteral("Close"), this);
  for (QPushButton* b : {accept, reject, other, previous, close}) buttons->addWidget(b);
  layout->addLayout(buttons);
  connect(accept, &QPushButton::clicked, this, &BinocularDialog::Accept);
  connect(reject, &QPushButton::clicked, this, &BinocularDialog::Reject);
  connect(other, &QPushButton::clicked, this, [this] { OtherCandidate(); });
  connect(previous, &QPushButton::clicked, this,
          [this] { Show(std::max(0, current_ - 1)); });
  connect(close, &QPushButton::clicked, this, &QDialog::accept);
  Show(0);
}

void BinocularDialog::Show(int index) {
  delete view_a_;
  delete view_b_;
  view_a_ = view_b_ = nullptr;
  candidates_.clear();
  candidate_ = 0;
  if (points_.empty()) {
    info_->setText(
        QStringLiteral("No binocular points in the first frame: nothing to confirm."));
    return;
  }
  current_ = std::clamp(index, 0, static_cast<int>(points_.size()) - 1);
  const Capture& capture = capture_->capture;
  const int frame = model_->points().frame;
  const ReconstructedPoint& point = model_->points().points[points_[current_]];
  const CentroidRef a = point.centroids[0];
  const CentroidRef b = point.centroids[1];
  const Camera& cam_a = capture.cameras[a.camera];
  const Camera& cam_b = capture.cameras[b.camera];
  const Eigen::Vector2d pixel_a = capture.frames[frame][a.camera][a.index];
  const Eigen::Vector2d pixel_b = capture.frames[frame][b.camera][b.index];
  const double depth_max = 4.0 * capture_->scene.radius_mm;
  const auto curve_in_b = EpipolarCurve(cam_a, pixel_a, cam_b, 50.0, depth_max);
  const auto curve_in_a = EpipolarCurve(cam_b, pixel_b, cam_a, 50.0, depth_max);

  // Other centroids of camera b on the band of a's epipolar curve.
  candidates_.push_back(b.index);
  const auto& centroids_b = capture.frames[frame][b.camera];
  for (int i = 0; i < static_cast<int>(centroids_b.size()); ++i) {
    if (i != b.index &&
        DistanceToPolyline(centroids_b[i], curve_in_b) < kCandidateBandPx) {
      candidates_.push_back(i);
    }
  }

  auto frame_view =
      std::make_shared<FrameView>(BuildFrameView(*capture_, nullptr, frame));
  auto make_view = [&](const CentroidRef& ref, const Camera& camera,
                       std::vector<Eigen::Vector2d> curve, const Eigen::Vector2d& pixel) {
    auto* view = new CameraView(ref.camera, camera, this);
    view->SetHomeBox(QRectF(pixel.x() - kCropHalfPx, pixel.y() - kCropHalfPx,
                            2 * kCropHalfPx, 2 * kCropHalfPx));
    DisplayState state;
    state.selected_camera = ref.camera;
    state.selected_centroid = ref.index;
    view->SetEpipolarCurves({std::move(curve)});
    view->SetFrame(frame_view, nullptr, nullptr, state);
    views_layout_->addWidget(view);
    return view;
  };
  view_a_ = make_view(a, cam_a, curve_in_a, pixel_a);
  view_b_ = make_view(b, cam_b, curve_in_b, pixel_b);
  const Eigen::Vector3d& x = point.position_in_world_mm;
  info_->setText(
      QStringLiteral(
          "Binocular point %1 of %2 (#%3): (%4, %5, %6) mm, residual %7 px, "
          "seen by %8 and %9 only. Candidate %10 of %11 on the epipolar band.%12")
          .arg(current_ + 1)
          .arg(points_.size())
          .arg(points_[current_])
          .arg(x.x(), 0, 'f', 1)
          .arg(x.y(), 0, 'f', 1)
          .arg(x.z(), 0, 'f', 1)
          .arg(point.residual_px, 0, 'f', 2)
          .arg(QString::fromStdString(cam_a.name), QString::fromStdString(cam_b.name))
          .arg(candidate_ + 1)
          .arg(candidates_.size())
          .arg(model_->Rejected(points_[current_]) ? QStringLiteral("  [rejected]")
                                                   : QString()));
}

void BinocularDialog::Next() {
  if (current_ + 1 < static_cast<int>(points_.size())) {
    Show(current_ + 1);
  } else {
    Show(current_);
    info_->setText(info_->text() + QStringLiteral("  -- last one."));
  }
}

void BinocularDialog::Accept() {
  if (points_.empty()) return;
  Next();
}

void BinocularDialog::Reject() {
  if (points_.empty()) return;
  model_->RejectPoint(points_[current_]);
  Next();
}

bool BinocularDialog::OtherCandidate() {
  if (points_.empty() || candidates_.size() < 2) return false;
  const int next = (candidate_ + 1) % static_cast<int>(candidates_.size());
  const Capture& capture = capture_->capture;
  const int frame = model_->points().frame;
  const ReconstructedPoint& point = model_->points().points[points_[current_]];
  const Reconstructor reconstructor(capture.cameras, ReconstructionOptions{});
  const FrameObservations observations =
      MakeFrameObservations(capture.cameras, capture.frames[frame], frame);
  const CentroidRef a = point.centroids[0];
  const CentroidRef b{point.centroids[1].camera, candidates_[next]};
  auto replacement = reconstructor.Triangulate(observations, {a, b});
  if (!replacement) return false;
  replacement->origin = PointOrigin::kBinocular;
  const std::vector<int> candidates = candidates_;
  model_->ReplacePoint(points_[current_], *replacement);
  Show(current_);
  // Keep the candidate list of the original match, now at `next`.
  candidates_ = candidates;
  candidate_ = next;
  return true;
}

}  // namespace skeltrack::ui
