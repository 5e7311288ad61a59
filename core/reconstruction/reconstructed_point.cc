#include "core/reconstruction/reconstructed_point.h"

namespace skeltrack {

std::string_view ToString(PointOrigin origin) {
  switch (origin) {
    case PointOrigin::kTrinocular:
      return "trinocular";
    case PointOrigin::kBinocular:
      return "binocular";
    case PointOrigin::kTracked:
      return "tracked";
  }
  return "unknown";
}

}  // namespace skeltrack
