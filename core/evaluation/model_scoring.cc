#include "core/evaluation/model_scoring.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/util/csv.h"

namespace skeltrack {

JointCentreTrack ReadTruthJointCentres(const std::filesystem::path& path) {
  const CsvTable table = CsvTable::Read(path.string());
  const int frame_col = table.RequireColumn("frame");
  const int joint_col = table.RequireColumn("joint");
  const int x_col = table.RequireColumn("x");
  const int y_col = table.RequireColumn("y");
  const int z_col = table.RequireColumn("z");
  JointCentreTrack track;
  std::map<std::string, int> joint_index;
  std::map<int, int> frame_index;
  for (const CsvTable::Row& row : table.rows()) {
    const int frame = static_cast<int>(table.Integer(row, frame_col));
    const std::string joint(table.Text(row, joint_col));
    const Eigen::Vector3d p(table.Double(row, x_col), table.Double(row, y_col),
                            table.Double(row, z_col));
    auto [jt, new_joint] =
        joint_index.try_emplace(joint, static_cast<int>(track.joints.size()));
    if (new_joint) {
      track.joints.push_back(joint);
      for (auto& frame_positions : track.positions_mm) frame_positions.emplace_back();
    }
    auto [ft, new_frame] =
        frame_index.try_emplace(frame, static_cast<int>(track.frames.size()));
    if (new_frame) {
      track.frames.push_back(frame);
      track.positions_mm.emplace_back(track.joints.size());
    }
    track.positions_mm[ft->second][jt->second] = p;
  }
  return track;
}

JointCentreScore ScoreJointCentres(const JointCentreTrack& model,
                                   const JointCentreTrack& truth) {
  JointCentreScore score;
  std::map<int, int> truth_frame;
  for (size_t i = 0; i < truth.frames.size(); ++i)
    truth_frame[truth.frames[i]] = static_cast<int>(i);
  std::vector<int> truth_joint(model.joints.size(), -1);
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const auto it = std::find(truth.joints.begin(), truth.joints.end(), model.joints[j]);
    if (it != truth.joints.end())
      truth_joint[j] = static_cast<int>(it - truth.joints.begin());
  }
  std::vector<double> sum_sq(model.joints.size(), 0.0);
  std::vector<double> max_error(model.joints.size(), 0.0);
  std::vector<int> samples(model.joints.size(), 0);
  double total_sq = 0.0;
  int total = 0;
  for (size_t i = 0; i < model.frames.size(); ++i) {
    const auto ft = truth_frame.find(model.frames[i]);
    if (ft == truth_frame.end()) continue;
    ++score.frames;
    for (size_t j = 0; j < model.joints.size(); ++j) {
      if (truth_joint[j] < 0) continue;
      const auto& m = model.positions_mm[i][j];
      const auto& t = truth.positions_mm[ft->second][truth_joint[j]];
      if (!m || !t) continue;
      const double e = (*m - *t).norm();
      sum_sq[j] += e * e;
      max_error[j] = std::max(max_error[j], e);
      ++samples[j];
      total_sq += e * e;
      ++total;
      score.max_mm = std::max(score.max_mm, e);
    }
  }
  for (size_t j = 0; j < model.joints.size(); ++j) {
    if (samples[j] == 0) continue;
    JointCentreScore::Joint joint;
    joint.name = model.joints[j];
    joint.samples = samples[j];
    joint.rms_mm = std::sqrt(sum_sq[j] / samples[j]);
    joint.max_mm = max_error[j];
    score.worst_joint_rms_mm = std::max(score.worst_joint_rms_mm, joint.rms_mm);
    score.joints.push_back(joint);
  }
  score.rms_mm = total > 0 ? std::sqrt(total_sq / total) : 0.0;
  return score;
}

std::optional<double> SegmentOriginError(
    const std::vector<Eigen::Vector3d>& model_offsets,
    const std::vector<Eigen::Vector3d>& truth_offsets) {
  const size_t n = model_offsets.size();
  if (n < 3 || truth_offsets.size() != n) return std::nullopt;
  Eigen::Vector3d model_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    model_mean += model_offsets[i];
    truth_mean += truth_offsets[i];
  }
  model_mean /= static_cast<double>(n);
  truth_mean /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    covariance +=
        (model_offsets[i] - model_mean) * (truth_offsets[i] - truth_mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Collinear markers leave the rotation about their line undefined.
  if (svd.singularValues()(1) <= 1e-6 * std::max(1.0, svd.singularValues()(0))) {
    return std::nullopt;
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Eigen::Matrix3d truth_from_model = svd.matrixV() * d * svd.matrixU().transpose();
  // The model's origin (0) mapped into the truth frame, whose origin is 0.
  const Eigen::Vector3d origin = truth_mean - truth_from_model * model_mean;
  return origin.norm();
}

}  // namespace skeltrack
