#include "core/simulation/motion_generator.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace skeltrack {
namespace {

constexpr double kDeg = M_PI / 180.0;

// 0 -> 1 with zero slope at both ends (cubic smoothstep) over [t0, t0 + rise].
double Ramp(double t, double t0, double rise) {
  if (rise <= 0.0) return t >= t0 ? 1.0 : 0.0;
  const double x = std::clamp((t - t0) / rise, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// A pulse: ramps up over `rise` from t0, holds `hold`, ramps down over `fall`.
double Pulse(double t, double t0, double rise, double hold, double fall) {
  return Ramp(t, t0, rise) * (1.0 - Ramp(t, t0 + rise + hold, fall));
}

// A phase window: sin^2 over [t0, t1], 0 outside (so motions start and end at rest).
double Window(double t, double t0, double t1) {
  if (t <= t0 || t >= t1) return 0.0;
  const double s = std::sin(M_PI * (t - t0) / (t1 - t0));
  return s * s;
}

// Writes DOF values by name, in degrees, onto a DOF vector.
class DofWriter {
 public:
  explicit DofWriter(const SkeletonDefinition& skeleton) : skeleton_(skeleton) {}
  int Index(const std::string& name) {
    auto it = cache_.find(name);
    if (it != cache_.end()) return it->second;
    const int index = skeleton_.FindDof(name);
    if (index < 0) throw std::invalid_argument("motion generator: unknown DOF " + name);
    cache_[name] = index;
    return index;
  }
  void Add(Eigen::VectorXd& dofs, const std::string& name, double degrees) {
    dofs[Index(name)] += degrees * kDeg;
  }
  // Adds to the left and right joint's DOF of the same name.
  void AddBoth(Eigen::VectorXd& dofs, const std::string& joint_dof, double degrees) {
    Add(dofs, "l_" + joint_dof, degrees);
    Add(dofs, "r_" + joint_dof, degrees);
  }

 private:
  const SkeletonDefinition& skeleton_;
  std::unordered_map<std::string, int> cache_;
};

// The root pose: position on the floor plane (mm), heading (yaw about Z),
// pitch (forward lean) and roll (sideways), rad.
struct RootPose {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
  double flight_mm = 0.0;  // height of the lowest foot point above the floor
};

void SetRoot(const RootPose& root, Eigen::VectorXd& dofs) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(root.yaw_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(root.pitch_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(root.roll_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d v = RotationVectorFromRotation(r);
  dofs[0] = root.x_mm;
  dofs[1] = root.y_mm;
  dofs[2] = 0.0;
  dofs[3] = v.x();
  dofs[4] = v.y();
  dofs[5] = v.z();
}

// Calibration: each joint in turn through its range (Herda et al. 3.1).
void Calibration(double t, DofWriter& w, Eigen::VectorXd& q, RootPose& root) {
  // Arms slightly away from the body throughout, so wrists stay visible.
  w.AddBoth(q, "shoulder.abduction", 10.0);
  auto circle = [&](const std::string& side, double t0, double t1) {
    const double e = Window(t, t0, t1);
    const double p = 2.0 * M_PI * 0.5 * (t - t0);
    w.Add(q, side + "_shoulder.flexion", e * (70.0 + 50.0 * std::sin(p)));
    w.Add(q, side + "_shoulder.abduction", e * (50.0 + 40.0 * std::cos(p)));
    w.Add(q, side + "_shoulder.internal_rotation", e * 35.0 * std::sin(1.4 * p));
    w.Add(q, side + "_elbow.flexion", e * 15.0);
  };
  circle("l", 1.0, 5.0);
  circle("r", 5.0, 9.0);
  {
    const double e = Window(t, 9.0, 12.0);
    const double p = 2.0 * M_PI * 0.7 * (t - 9.0);
    w.AddBoth(q, "shoulder.abduction", e * 25.0);
    w.AddBoth(q, "shoulder.flexion", e * 20.0);
    w.AddBoth(q, "elbow.flexion", e * 120.0 * (0.5 - 0.5 * std::cos(p)));
    w.AddBoth(q, "elbow.pronation", e * 60.0 * std::sin(0.8 * p));
  }
  {
    const double e = Window(t, 12.0, 14.0);
    const double p = 2.0 * M_PI * 1.0 * (t - 12.0);
    w.AddBoth(q, "elbow.flexion", e * 70.0);
    w.AddBoth(q, "wrist.flexion", e * 50.0 * std::sin(p));
    w.AddBoth(q, "wrist.radial_deviation", e * 20.0 * std::cos(p));
  }
  auto hip = [&](const std::string& side, double t0, double t1) {
    const double e = Window(t, t0, t1);
    const double p = 2.0 * M_PI * 0.5 * (t - t0);
    w.Add(q, side + "_hip.flexion", e * (35.0 + 25.0 * std::sin(p)));
    w.Add(q, side + "_hip.abduction", e * (20.0 + 15.0 * std::cos(p)));
    w.Add(q, side + "_hip.internal_rotation", e * 25.0 * std::sin(1.5 * p));
    w.Add(q, side + "_knee.flexion", e * 25.0);
  };
  hip("l", 14.0, 18.0);
  hip("r", 18.0, 22.0);
  auto knee = [&](const std::string& side, double t0, double t1) {
    const double e = Window(t, t0, t1);
    const double p = 2.0 * M_PI * 0.75 * (t - t0);
    w.Add(q, side + "_hip.flexion", e * 25.0);
    w.Add(q, side + "_knee.flexion", e * (50.0 + 40.0 * std::sin(p - M_PI / 2.0) + 40.0));
  };
  knee("l", 22.0, 24.0);
  knee("r", 24.0, 26.0);
  {
    const double e = Window(t, 26.0, 29.0);
    const double p = 2.0 * M_PI * 0.66 * (t - 26.0);
    w.Add(q, "lumbar.flexion", e * 35.0 * std::sin(p));
    w.Add(q, "lumbar.lateral_bend", e * 20.0 * std::cos(p));
    w.Add(q, "lumbar.axial_rotation", e * 30.0 * std::sin(1.5 * p));
  }
  {
    const double e = Window(t, 29.0, 31.0);
    const double p = 2.0 * M_PI * 1.0 * (t - 29.0);
    w.Add(q, "neck.flexion", e * 30.0 * std::sin(p));
    w.Add(q, "neck.lateral_bend", e * 20.0 * std::cos(p));
    w.Add(q, "neck.axial_rotation", e * 45.0 * std::sin(1.5 * p));
  }
  // Ankles: the foot lifted a little (hip and knee flexed), then circled.
  auto ankle = [&](const std::string& side, double t0, double t1) {
    const double e = Window(t, t0, t1);
    const double p = 2.0 * M_PI * 0.8 * (t - t0);
    w.Add(q, side + "_hip.flexion", e * 30.0);
    w.Add(q, side + "_knee.flexion", e * 45.0);
    w.Add(q, side + "_ankle.dorsiflexion", e * 25.0 * std::sin(p));
    w.Add(q, side + "_ankle.inversion", e * 20.0 * std::cos(p));
  };
  ankle("l", 31.0, 33.0);
  ankle("r", 33.0, 35.0);
  // The subject turns slowly to and fro, so that every camera sees each side.
  root.yaw_rad = 30.0 * kDeg * std::sin(2.0 * M_PI * t / 35.0);
}

// Karate: guard stance, punches, kicks, a turn, steps. Moves are fast pulses
// (rise times of 0.1-0.2 s) for large accelerations.
void Karate(double t, DofWriter& w, Eigen::VectorXd& q, RootPose& root) {
  const double stance = Ramp(t, 0.3, 0.5);
  // Guard: fists before the chest, knees bent, feet apart.
  w.AddBoth(q, "shoulder.flexion", stance * 45.0);
  w.AddBoth(q, "shoulder.abduction", stance * 15.0);
  w.AddBoth(q, "elbow.flexion", stance * 105.0);
  w.AddBoth(q, "hip.abduction", stance * 12.0);
  w.AddBoth(q, "hip.flexion", stance * 18.0);
  w.AddBoth(q, "knee.flexion", stance * 30.0);
  w.AddBoth(q, "ankle.dorsiflexion", stance * 12.0);
  // Punches: right, left, right, left.
  const double punch_times[] = {1.2, 1.8, 2.4, 3.0};
  for (int i = 0; i < 4; ++i) {
    const std::string side = i % 2 == 0 ? "r" : "l";
    const double e = Pulse(t, punch_times[i], 0.12, 0.12, 0.25);
    w.Add(q, side + "_shoulder.flexion", e * 45.0);
    w.Add(q, side + "_elbow.flexion", -e * 100.0);
    w.Add(q, side + "_elbow.pronation", e * 80.0);
    w.Add(q, "lumbar.axial_rotation", (side == "r" ? 1.0 : -1.0) * e * 20.0);
  }
  // Front kick (right), then side kick (left).
  {
    const double lift = Pulse(t, 3.8, 0.2, 0.35, 0.3);
    const double snap = Pulse(t, 4.0, 0.1, 0.1, 0.12);
    w.Add(q, "r_hip.flexion", lift * 75.0);
    w.Add(q, "r_knee.flexion", lift * 60.0 - snap * 85.0);
    w.Add(q, "r_ankle.dorsiflexion", -snap * 30.0);
  }
  {
    const double lift = Pulse(t, 5.4, 0.2, 0.4, 0.3);
    const double snap = Pulse(t, 5.6, 0.1, 0.15, 0.12);
    w.Add(q, "l_hip.abduction", lift * 55.0);
    w.Add(q, "l_hip.flexion", lift * 30.0);
    w.Add(q, "l_knee.flexion", lift * 70.0 - snap * 95.0);
    w.Add(q, "lumbar.lateral_bend", -lift * 25.0);
  }
  // Turn 90 deg left, step forward twice with a down block each time.
  const double turn = Ramp(t, 6.6, 0.5);
  root.yaw_rad = turn * 90.0 * kDeg;
  const double step1 = Ramp(t, 7.5, 0.35);
  const double step2 = Ramp(t, 8.6, 0.35);
  const double along = 450.0 * (step1 + step2);
  root.x_mm = std::cos(root.yaw_rad) * along;
  root.y_mm = std::sin(root.yaw_rad) * along;
  for (double t0 : {7.5, 8.6}) {
    const double step = Pulse(t, t0, 0.17, 0.0, 0.18);
    w.Add(q, "l_hip.flexion", step * 35.0);
    w.Add(q, "l_knee.flexion", step * 40.0);
    const double block = Pulse(t, t0 + 0.25, 0.12, 0.2, 0.3);
    w.Add(q, "l_shoulder.flexion", -block * 25.0);
    w.Add(q, "l_shoulder.abduction", block * 30.0);
    w.Add(q, "l_elbow.flexion", -block * 80.0);
  }
  // Final high kick (right) and return to guard.
  {
    const double lift = Pulse(t, 9.8, 0.18, 0.3, 0.35);
    const double snap = Pulse(t, 10.0, 0.08, 0.1, 0.12);
    w.Add(q, "r_hip.flexion", lift * 85.0);
    w.Add(q, "r_knee.flexion", lift * 70.0 - snap * 95.0);
    w.Add(q, "l_knee.flexion", lift * 10.0);
    w.Add(q, "lumbar.flexion", -lift * 15.0);
  }
  root.pitch_rad = stance * 3.0 * kDeg;
}

// Counter-movement jump with arm swing, flight and landing.
void Jump(double t, DofWriter& w, Eigen::VectorXd& q, RootPose& root) {
  const double dip = Pulse(t, 0.8, 0.5, 0.1, 0.25);
  w.AddBoth(q, "hip.flexion", dip * 65.0);
  w.AddBoth(q, "knee.flexion", dip * 95.0);
  w.AddBoth(q, "ankle.dorsiflexion", dip * 25.0);
  w.Add(q, "lumbar.flexion", dip * 25.0);
  w.AddBoth(q, "shoulder.flexion", -dip * 45.0);
  const double swing = Pulse(t, 1.35, 0.35, 0.25, 0.5);
  w.AddBoth(q, "shoulder.flexion", swing * 130.0);
  // Plantar flexion at take-off and in flight.
  const double extend = Pulse(t, 1.55, 0.1, 0.35, 0.1);
  w.AddBoth(q, "ankle.dorsiflexion", -extend * 35.0);
  // Ballistic flight: 0.42 s in the air.
  const double take_off = 1.65;
  const double flight = 0.42;
  if (t > take_off && t < take_off + flight) {
    const double tau = t - take_off;
    root.flight_mm = 0.5 * 9810.0 * tau * (flight - tau);
  }
  w.AddBoth(q, "knee.flexion", Pulse(t, take_off + 0.15, 0.12, 0.05, 0.12) * 25.0);
  const double land = Pulse(t, take_off + flight, 0.15, 0.1, 0.6);
  w.AddBoth(q, "hip.flexion", land * 45.0);
  w.AddBoth(q, "knee.flexion", land * 70.0);
  w.AddBoth(q, "ankle.dorsiflexion", land * 20.0);
  w.AddBoth(q, "shoulder.flexion", land * 30.0);
  root.x_mm = 350.0 * Ramp(t, take_off, flight);
}

// Walking on a circle (1.6 m radius, 1.1 m/s, 0.9 strides/s).
void Walk(double t, DofWriter& w, Eigen::VectorXd& q, RootPose& root) {
  const double start = Ramp(t, 0.0, 0.8);
  const double radius_mm = 1600.0;
  const double speed_mm_s = 1100.0;
  // Arc length grows smoothly from rest.
  const double s = speed_mm_s * std::max(0.0, t - 0.4);
  const double heading = s / radius_mm;
  root.x_mm = radius_mm * std::sin(heading);
  root.y_mm = radius_mm * (1.0 - std::cos(heading));
  root.yaw_rad = heading;
  const double phase = 2.0 * M_PI * 0.9 * t;
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "l_" : "r_";
    const double ph = phase + (side == 0 ? 0.0 : M_PI);
    const double swing = std::max(0.0, std::sin(ph + 0.6));
    w.Add(q, p + "hip.flexion", start * (8.0 + 22.0 * std::sin(ph)));
    w.Add(q, p + "knee.flexion", start * (6.0 + 58.0 * swing * swing));
    w.Add(q, p + "ankle.dorsiflexion", start * 10.0 * std::sin(ph - 0.8));
    w.Add(q, p + "shoulder.flexion", -start * 22.0 * std::sin(ph));
    w.Add(q, p + "shoulder.abduction", 8.0);
    w.Add(q, p + "elbow.flexion", start * (20.0 + 12.0 * std::sin(ph - M_PI)));
  }
  w.Add(q, "lumbar.axial_rotation", start * 6.0 * std::sin(phase));
  root.roll_rad = start * 3.0 * kDeg * std::sin(phase);
  root.pitch_rad = start * 4.0 * kDeg;
}

}  // namespace

std::string_view ToString(MotionKind kind) {
  switch (kind) {
    case MotionKind::kCalibration:
      return "calibration";
    case MotionKind::kKarate:
      return "karate";
    case MotionKind::kJump:
      return "jump";
    case MotionKind::kWalk:
      return "walk";
  }
  return "calibration";
}

std::optional<MotionKind> MotionKindFromString(std::string_view text) {
  for (MotionKind k : {MotionKind::kCalibration, MotionKind::kKarate, MotionKind::kJump,
                       MotionKind::kWalk}) {
    if (ToString(k) == text) return k;
  }
  return std::nullopt;
}

const OptionRegistry<MotionOptions>& MotionOptions::Registry() {
  static const OptionRegistry<MotionOptions> registry{{
      {"rate", "frame rate of the procedural motion", "Hz", &MotionOptions::frame_rate_hz,
       10.0, 2000.0},
      {"duration", "length of the motion (0: the motion's own length)", "s",
       &MotionOptions::duration_s, 0.0, 3600.0},
      {"speed", "playback speed factor of the motion", "", &MotionOptions::speed, 0.1,
       10.0},
  }};
  return registry;
}

std::string MotionOptions::Check() const { return Registry().Check(*this); }

double MotionDuration(MotionKind kind) {
  switch (kind) {
    case MotionKind::kCalibration:
      return 35.0;
    case MotionKind::kKarate:
      return 11.5;
    case MotionKind::kJump:
      return 4.0;
    case MotionKind::kWalk:
      return 8.0;
  }
  return 10.0;
}

std::vector<Eigen::VectorXd> GenerateMotion(const ProceduralSubject& subject,
                                            MotionKind kind,
                                            const MotionOptions& options) {
  const std::string error = options.Check();
  if (!error.empty()) throw std::invalid_argument("motion options: " + error);
  const SkeletonDefinition& skeleton = *subject.skeleton;
  const double duration = options.duration_s > 0.0 ? options.duration_s
                                                   : MotionDuration(kind) / options.speed;
  const int num_frames =
      std::max(1, static_cast<int>(std::lround(duration * options.frame_rate_hz)));
  DofWriter writer(skeleton);
  const int l_ankle = skeleton.FindJoint("l_ankle");
  const int r_ankle = skeleton.FindJoint("r_ankle");
  const int l_toe = skeleton.FindEndSite("l_toe");
  const int r_toe = skeleton.FindEndSite("r_toe");
  // Height of the ankle centre above the sole (Drillis & Contini 0.039 H).
  const double ankle_height_mm = 0.039 * subject.options.height_mm;
  std::vector<Eigen::VectorXd> frames;
  frames.reserve(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    double t = f / options.frame_rate_hz * options.speed;
    if (kind != MotionKind::kWalk) t = std::min(t, MotionDuration(kind));
    Eigen::VectorXd q = RestDofs(skeleton);
    RootPose root;
    switch (kind) {
      case MotionKind::kCalibration:
        Calibration(t, writer, q, root);
        break;
      case MotionKind::kKarate:
        Karate(t, writer, q, root);
        break;
      case MotionKind::kJump:
        Jump(t, writer, q, root);
        break;
      case MotionKind::kWalk:
        Walk(t, writer, q, root);
        break;
    }
    q = ClampToLimits(skeleton, q);
    SetRoot(root, q);
    // Ground contact: FK is linear in the root translation, so one pose at
    // height 0 gives the shift that puts the lowest foot point on the floor.
    const Pose pose = ComputePose(skeleton, q, subject.bone_lengths_mm);
    double lowest = 1e300;
    for (int j : {l_ankle, r_ankle}) {
      if (j >= 0)
        lowest = std::min(lowest, pose.joint_in_world_mm[j].z() - ankle_height_mm);
    }
    for (int e : {l_toe, r_toe}) {
      if (e >= 0) lowest = std::min(lowest, pose.end_site_in_world_mm[e].z());
    }
    q[2] = -lowest + root.flight_mm;
    frames.push_back(std::move(q));
  }
  return frames;
}

}  // namespace skeltrack
