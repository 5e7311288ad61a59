#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace skeltrack {

// The prediction of four-frame tracking (Malik, Dracos & Papantoniou 1993;
// Herda et al. 2.3): a segment from the zero-displacement position (the
// marker where it was in frame f) to the position predicted for f+1 from the
// motion in f-1, f, with a neighbourhood radius around it. A segment, not a
// point, so that a subject who suddenly stops is still found.
template <int Dim>
struct PredictionSegment {
  using Vector = Eigen::Matrix<double, Dim, 1>;
  Vector start = Vector::Zero();  // zero displacement (position in f)
  Vector end = Vector::Zero();    // predicted position in f+1
  double radius = 0.0;            // neighbourhood around the segment (mm or px)

  // Distance of a point from the segment (same unit as radius).
  double Distance(const Vector& point) const {
    const Vector d = end - start;
    const double length_sq = d.squaredNorm();
    double s = 0.0;
    if (length_sq > 0.0) s = std::clamp((point - start).dot(d) / length_sq, 0.0, 1.0);
    return (point - (start + s * d)).norm();
  }
  bool Contains(const Vector& point, double radius_factor = 1.0) const {
    return Distance(point) <= radius * radius_factor;
  }
};

using PredictionSegment3d = PredictionSegment<3>;
using PredictionSegment2d = PredictionSegment<2>;

// Which of the three cases of Malik et al. a prediction came from.
enum class PredictionCase {
  kLinked,      // the particle is linked into f-1: its own velocity
  kCorrelated,  // not linked, but linked neighbours nearby: their mean motion
  kDefault,     // neither: the default displacement
};

// The smoothness cost of a candidate for f+1 extended into f+2 (Malik et al.:
// the candidate with the smallest acceleration wins): |x2 - 2 x1 + x0| where
// x0 = position in f, x1 = the candidate in f+1, x2 = its extension in f+2.
template <typename Vector>
double AccelerationNorm(const Vector& x0, const Vector& x1, const Vector& x2) {
  return (x2 - 2.0 * x1 + x0).norm();
}

}  // namespace skeltrack
