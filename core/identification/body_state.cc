#include "core/identification/body_state.h"

namespace skeltrack {

bool BodyState::Related(int label_a, int label_b) const {
  const int ja = anchors[label_a].joint;
  const int jb = anchors[label_b].joint;
  if (ja < 0 || jb < 0) return false;
  if (ja == jb) return true;
  const int n = static_cast<int>(joint_parent.size());
  if (ja < n && joint_parent[ja] == jb) return true;
  if (jb < n && joint_parent[jb] == ja) return true;
  return false;
}

double BodyState::JointDistanceMm(int label_a, int label_b) const {
  return (anchors[label_a].joint_in_world_mm - anchors[label_b].joint_in_world_mm).norm();
}

}  // namespace skeltrack
