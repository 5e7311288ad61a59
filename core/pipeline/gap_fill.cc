#include "core/pipeline/gap_fill.h"

#include <glog/logging.h>

#include <algorithm>
#include <limits>
#include <optional>

namespace skeltrack {
namespace {

bool Measured(MarkerSource source) {
  return source != MarkerSource::kPredicted && source != MarkerSource::kMissing;
}

}  // namespace

std::string GapFillOptions::Check() const { return Registry().Check(*this); }

const OptionRegistry<GapFillOptions>& GapFillOptions::Registry() {
  using O = GapFillOptions;
  static const OptionRegistry<O> registry{{
      {"gap-fill",
       "Once tracked, fill the frames a label was placed by the model from the measured "
       "frames on either side",
       "", &O::enabled, 0.0, 1.0},
      {"gap-interpolate",
       "A placed run of at most this many frames between two measured ones is "
       "interpolated linearly",
       "frames", &O::max_interpolated_frames, 0.0, 1e6},
      {"gap-min-separation",
       "A filled position nearer than this to another label's point stays placed", "mm",
       &O::min_separation_mm, 0.0, 1e6},
      {"gap-max-correction",
       "A longer run is corrected to meet its measured sides unless they are further "
       "than this from the placement",
       "mm", &O::max_correction_mm, 1e-3, 1e6},
  }};
  return registry;
}

GapFillStats FillPlacedGaps(const GapFillOptions& options, TrackResult* result,
                            const SegmentRotationFn& segment_rotation,
                            std::vector<uint8_t>* filled) {
  CHECK_EQ(options.Check(), "");
  CHECK(filled == nullptr || filled->size() == result->points.size());
  GapFillStats stats;
  if (!options.enabled) return stats;
  const int n = result->num_frames;
  auto point = [&](int f, int l) -> LabelledPoint& { return result->At(f, l); };
  auto measured = [&](int f, int l) {
    return f >= 0 && f < n && Measured(point(f, l).source);
  };
  // Nearest distance from p to another label's point (measured, placed or
  // filled) in frame f.
  auto nearest_other = [&](int f, int l, const Eigen::Vector3d& p) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < result->NumLabels(); ++k) {
      if (k == l || point(f, k).source == MarkerSource::kMissing) continue;
      best = std::min(best, (point(f, k).position_mm - p).norm());
    }
    return best;
  };
  // Moves label l in frame f to p unless p is on another's marker.
  auto fill = [&](int f, int l, const Eigen::Vector3d& p) {
    LabelledPoint& out = point(f, l);
    if (nearest_other(f, l, p) < options.min_separation_mm &&
        nearest_other(f, l, out.position_mm) >= options.min_separation_mm) {
      ++stats.frames_kept_apart;
      return;
    }
    out.position_mm = p;
    ++stats.frames_filled;
    if (filled) (*filled)[static_cast<size_t>(f) * result->NumLabels() + l] = 1;
  };
  for (int l = 0; l < result->NumLabels(); ++l) {
    for (int f = 0; f < n;) {
      if (point(f, l).source != MarkerSource::kPredicted) {
        ++f;
        continue;
      }
      int g = f;
      while (g + 1 < n && point(g + 1, l).source == MarkerSource::kPredicted) ++g;
      const int a = f - 1;
      const int b = g + 1;
      const int length = g - f + 1;
      const bool before = measured(a, l);
      const bool after = measured(b, l);
      if (before && after && length <= options.max_interpolated_frames) {
        const Eigen::Vector3d pa = point(a, l).position_mm;
        const Eigen::Vector3d pb = point(b, l).position_mm;
        for (int x = f; x <= g; ++x) {
          const double t = static_cast<double>(x - a) / (b - a);
          fill(x, l, (1.0 - t) * pa + t * pb);
        }
        ++stats.runs_interpolated;
        f = b;
        continue;
      }
      // Where a measured side m continues to at the run's end e next to it
      // (its position plus its velocity: from the measured frame beyond it,
      // else the placement's) less the placement there.
      auto side = [&](int m, int e, int step) -> std::optional<Eigen::Vector3d> {
        if (!measured(m, l)) return std::nullopt;
        const Eigen::Vector3d pm = point(m, l).position_mm;
        Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
        if (measured(m - step, l)) {
          velocity = pm - point(m - step, l).position_mm;
        } else if (length > 1) {
          velocity = point(e + step, l).position_mm - point(e, l).position_mm;
        }
        const Eigen::Vector3d correction = pm + velocity - point(e, l).position_mm;
        if (!(correction.norm() <= options.max_correction_mm)) return std::nullopt;
        return correction;
      };
      const std::optional<Eigen::Vector3d> first = side(a, f, 1);
      const std::optional<Eigen::Vector3d> last = side(b, g, -1);
      if (!first && !last) {
        f = b;
        continue;
      }
      // The corrections in the segment's frame when the skeleton gives it in
      // every frame of the run: they turn with it.
      std::vector<Eigen::Matrix3d> rotations;
      if (segment_rotation) {
        rotations.resize(length);
        for (int x = f; x <= g; ++x) {
          if (!segment_rotation(x, l, &rotations[x - f])) {
            rotations.clear();
            break;
          }
        }
      }
      Eigen::Vector3d c_first = first.value_or(Eigen::Vector3d::Zero());
      Eigen::Vector3d c_last = last.value_or(Eigen::Vector3d::Zero());
      if (!rotations.empty()) {
        c_first = rotations.front().transpose() * c_first;
        c_last = rotations.back().transpose() * c_last;
      }
      for (int x = f; x <= g; ++x) {
        double w = 0.0;  // share of the last side's correction
        if (first && last) {
          w = length > 1 ? static_cast<double>(x - f) / (g - f) : 0.5;
        } else if (last) {
          w = 1.0;
        }
        Eigen::Vector3d c = (1.0 - w) * c_first + w * c_last;
        if (!rotations.empty()) c = rotations[x - f] * c;
        fill(x, l, point(x, l).position_mm + c);
      }
      ++stats.runs_corrected;
      f = b;
    }
  }
  return stats;
}

}  // namespace skeltrack
