#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/simulation/procedural_subject.h"
#include "core/util/option_registry.h"

namespace skeltrack {

// The procedural subject's motions.
enum class MotionKind {
  // Each major joint in turn through its range (shoulders, elbows, wrists,
  // hips, knees, spine, neck, ankles), as Herda et al. 3.1 ask of a
  // calibration motion, turning slowly to and fro; 35 s.
  kCalibration,
  // A karate-like sequence: guard stance, punches, front and side kicks, a
  // turn and steps, with fast accelerations; about 12 s.
  kKarate,
  // A counter-movement jump with flight and landing; about 4 s.
  kJump,
  // Walking on a circle of 1.6 m radius at 1.1 m/s; about 8 s.
  kWalk,
};
std::string_view ToString(MotionKind kind);
std::optional<MotionKind> MotionKindFromString(std::string_view text);

struct MotionOptions {
  double frame_rate_hz = 100.0;  // sampling rate, Hz
  // Length of the motion, s; 0 keeps the motion's own length. A longer
  // duration repeats (walk) or holds the final pose.
  double duration_s = 0.0;
  // Playback speed factor: 2 runs the motion twice as fast (same frame rate).
  double speed = 1.0;

  static const OptionRegistry<MotionOptions>& Registry();
  std::string Check() const;
};

// The natural length of a motion, s.
double MotionDuration(MotionKind kind);

// DOF vectors (skeleton NumDofs(), root translation mm, rotations rad) per
// frame. The root height keeps the lowest foot point on the floor (z = 0,
// world Z up) except in a jump's flight. Throws std::invalid_argument on bad
// options.
std::vector<Eigen::VectorXd> GenerateMotion(const ProceduralSubject& subject,
                                            MotionKind kind,
                                            const MotionOptions& options);

}  // namespace skeltrack
