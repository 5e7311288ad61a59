#include "core/pipeline/skeleton_tracker_test_scene.h"

#include "core/calibration/calibrator.h"
#include "core/simulation/motion_generator.h"
#include "core/simulation/procedural_subject.h"
#include "core/simulation/rig.h"
#include "core/simulation/simulator.h"

namespace skeltrack::testing {

TrackingScene MakeTrackingScene(int num_cameras, double duration_s) {
  TrackingScene scene;
  const ProceduralSubject subject = MakeDefaultSubject(SubjectOptions{});
  MotionOptions calibration_motion;
  calibration_motion.frame_rate_hz = 50.0;
  const SubjectMotion calibration = AnimateSubject(
      subject, GenerateMotion(subject, MotionKind::kCalibration, calibration_motion),
      calibration_motion.frame_rate_hz);
  CalibrationOptions calibration_options;
  calibration_options.max_fit_frames = 60;  // enough for the test, and fast
  scene.model = Calibrate(calibration.markers, subject.ToMarkerSet(), DefaultSkeleton(),
                          calibration_options, "calibration")
                    .model;
  MotionOptions karate;
  karate.frame_rate_hz = 100.0;
  karate.duration_s = duration_s;
  const SubjectMotion motion =
      AnimateSubject(subject, GenerateMotion(subject, MotionKind::kKarate, karate),
                     karate.frame_rate_hz);
  RigOptions rig;
  rig.num_cameras = num_cameras;
  const std::vector<Camera> cameras =
      GenerateRig(ComputeMotionVolume(motion.markers, Eigen::Vector3d::UnitZ()), rig);
  Simulation simulation = Simulate(motion.markers, subject.ToMarkerSet(), cameras,
                                   SimulatorOptions{}, &motion.joints);
  scene.capture = std::move(simulation.capture);
  scene.truth_markers = std::move(simulation.truth_markers);
  scene.truth_centroids = std::move(simulation.truth_centroids);
  scene.seed = std::move(simulation.seed);
  return scene;
}

}  // namespace skeltrack::testing
