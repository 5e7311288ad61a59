#include "core/geometry/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace skeltrack {
namespace {

// Reference values below were produced ONCE with OpenCV 4.6.0 (Debian
// python3-opencv 4.6.0+dfsg-12), and are embedded so that neither the build nor
// the tests depend on OpenCV:
//   R, _ = cv2.Rodrigues(np.array(rvec, dtype=np.float64))
//   v, _ = cv2.Rodrigues(R)
//   img, _ = cv2.projectPoints(world.reshape(-1, 1, 3), rvec, tvec, K, dist)
//   und = cv2.undistortPoints(img, K, dist)                       # 5 iterations
//   und_iter = cv2.undistortPointsIter(img, K, dist, None, None,
//       (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 1000, 1e-16))

struct RodriguesCase {
  Eigen::Vector3d rodrigues;
  double rotation[9];  // row-major, cv2.Rodrigues(rvec)
};

const RodriguesCase kRodriguesCases[] = {
    {{0.1, -2.3, 0.05},
     {-0.6651524895587763, -0.08851625039987254, -0.7414425392765841,
      -0.05621122153154684, 0.996067188262733, -0.06848689685118053, 0.7445887886663977,
      -0.00387683911452915, -0.6675121766011364}},
    {{1.2, 0.4, -0.7},
     {0.7278045530438778, 0.6814212722500337, -0.07723718206761843, -0.2794095352071457,
      0.1917889036533607, -0.9408226868389008, -0.6262833577574353, 0.7063158402305495,
      0.32998043826185336}},
    {{3.0, 0.5, 0.2},
     {0.9377040435775965, 0.31608481757903173, 0.14422730238846795, 0.3283561109285871,
      -0.9419153312362916, -0.07055333583807773, 0.1135490690145796, 0.11351606440525232,
      -0.9870261962318249}},
    {{1e-9, 0.0, 0.0},
     {1.0, 0.0, 0.0, 0.0, 1.0, -9.999999999999999e-10, 0.0, 9.999999999999999e-10, 1.0}},
    {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}},
};

Eigen::Matrix3d RowMajor(const double* values) {
  Eigen::Matrix3d m;
  m << values[0], values[1], values[2], values[3], values[4], values[5], values[6],
      values[7], values[8];
  return m;
}

// A camera turned about its centre and moved: its centre moves by the shift
// alone, its rotation is the turn's times the old one, and a point straight
// ahead of it before lies off its axis by the turn's angle after.
TEST(CameraTest, TurnedAndMovedAboutItsOwnCentre) {
  Camera camera;
  camera.K << 1000, 0, 640, 0, 1000, 512, 0, 0, 1;
  camera.cam_from_world_rotation =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, -0.1).normalized())
          .toRotationMatrix();
  camera.cam_from_world_translation_mm = Eigen::Vector3d(10.0, -20.0, 3000.0);
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d shift(4.0, -2.0, 1.0);
  const Camera moved = TurnedAndMoved(camera, turn, shift);
  EXPECT_LT((moved.CenterInWorld() - camera.CenterInWorld() - shift).norm(), 1e-9);
  EXPECT_LT(
      (moved.cam_from_world_rotation - turn * camera.cam_from_world_rotation).norm(),
      1e-12);
  EXPECT_EQ(moved.K, camera.K);
  const Camera turned = TurnedAndMoved(camera, turn);
  EXPECT_LT((turned.CenterInWorld() - camera.CenterInWorld()).norm(), 1e-9);
  // 3 m straight ahead: the principal point before, 10 px (1000 px x 0.01 rad) off after.
  const Eigen::Vector3d ahead =
      camera.CenterInWorld() +
      camera.cam_from_world_rotation.transpose() * Eigen::Vector3d(0.0, 0.0, 3000.0);
  EXPECT_NEAR((*camera.Project(ahead) - Eigen::Vector2d(640, 512)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((*turned.Project(ahead) - Eigen::Vector2d(640, 512)).norm(), 10.0, 0.01);
}

TEST(RodriguesTest, MatchesOpenCv) {
  for (const RodriguesCase& c : kRodriguesCases) {
    const Eigen::Matrix3d expected = RowMajor(c.rotation);
    EXPECT_LT((RotationFromRodrigues(c.rodrigues) - expected).cwiseAbs().maxCoeff(),
              1e-15)
        << c.rodrigues.transpose();
    EXPECT_LT((RodriguesFromRotation(expected) - c.rodrigues).norm(), 1e-12)
        << c.rodrigues.transpose();
  }
}

TEST(RodriguesTest, InverseMatchesOpenCvIncludingHalfTurn) {
  // cv2.Rodrigues([[0,-1,0],[1,0,0],[0,0,1]]) -> (0, 0, pi/2)
  Eigen::Matrix3d quarter;
  quarter << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((RodriguesFromRotation(quarter) - Eigen::Vector3d(0, 0, M_PI / 2)).norm(),
            1e-15);
  // cv2.Rodrigues(diag(-1, 1, -1)) -> (0, pi, 0); at pi the sign is a free
  // choice, so we check the axis up to sign and the round trip.
  const Eigen::Matrix3d half = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  const Eigen::Vector3d v = RodriguesFromRotation(half);
  EXPECT_NEAR(std::abs(v.y()), M_PI, 1e-12);
  EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_NEAR(v.z(), 0.0, 1e-12);
  EXPECT_LT((RotationFromRodrigues(v) - half).norm(), 1e-12);
}

TEST(RodriguesTest, RandomRoundTripAndOrthonormalisation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> axis(-1.0, 1.0), angle(0.0, M_PI - 1e-6);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d r =
        Eigen::Vector3d(axis(rng), axis(rng), axis(rng)).normalized() * angle(rng);
    const Eigen::Matrix3d rotation = RotationFromRodrigues(r);
    EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
    EXPECT_LT((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm(),
              1e-12);
    EXPECT_LT((RodriguesFromRotation(rotation) - r).norm(), 1e-9) << r.transpose();
  }
  // A slightly perturbed matrix (as printed with few digits) is projected
  // onto the nearest rotation first.
  const Eigen::Vector3d r(0.3, -0.2, 0.9);
  Eigen::Matrix3d noisy = RotationFromRodrigues(r);
  noisy(0, 1) += 1e-6;
  EXPECT_LT((RodriguesFromRotation(noisy) - r).norm(), 1e-5);
}

struct OpenCvCamera {
  Camera camera;
  double world[15];
  double pixels[10];            // cv2.projectPoints
  double undistorted[10];       // cv2.undistortPoints (5 iterations)
  double undistorted_iter[10];  // cv2.undistortPointsIter (to convergence)
};

Camera MakeCamera(double fx, double fy, double cx, double cy, std::array<double, 5> dist,
                  const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) {
  Camera camera;
  camera.name = "cam";
  camera.width_px = 1920;
  camera.height_px = 1080;
  camera.K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  camera.distortion = dist;
  camera.cam_from_world_rotation = RotationFromRodrigues(rvec);
  camera.cam_from_world_translation_mm = tvec;
  return camera;
}

std::vector<OpenCvCamera> OpenCvCameras() {
  return {
      {MakeCamera(1400.0, 1390.0, 640.0, 512.0, {-0.21, 0.08, 0.001, -0.0005, -0.01},
                  {0.1, -2.3, 0.05}, {120.0, 900.0, 5200.0}),
       {-763.1, -881.2, 951.6, -1451.1, -1222.3, 935.2, 540.8, -108.2, 903.5, -1668.1,
        -18.7, -362.5, -1702.0, -1654.5, 2156.0},
       {640.0075824602735, 511.9959154353973, 838.7635197966746, 393.6308844903827,
        390.536718421285, 704.6646213058417, 1121.9030188161678, 831.3110764740793,
        530.4337524799787, 77.353051170973},
       {5.416043132699338e-06, -2.9385357565673495e-06, 0.14285654744848006,
        -0.08570658275708584, -0.18000621824256816, 0.13998983454984282,
        0.35713571267351385, 0.2380872900108151, -0.08000520473148164,
        -0.31999587809947255},
       {5.4160431326993355e-06, -2.9385357565673465e-06, 0.14285654744874093,
        -0.08570658275724831, -0.18000621824809843, 0.13998983455404718,
        0.3571357326170338, 0.23808730289867985, -0.08000520503670572,
        -0.31999587938073226}},
      {MakeCamera(900.0, 905.0, 960.5, 540.25, {0.35, -0.4, -0.002, 0.003, 0.2},
                  {1.2, 0.4, -0.7}, {-300.0, 50.0, 3000.0}),
       {-394.0, 901.2, 353.9, 366.9, 831.2, 432.5, -1870.9, 1128.4, 94.8, 293.1, 2256.3,
        -636.8, 623.4, -448.0, 627.0},
       {960.5017140029912, 540.2432958664491, 1090.515981437494, 461.8040985122386,
        796.1181074112825, 668.8154133453611, 1299.5749187619908, 766.8792181529238,
        886.3214457562552, 240.49513916481266},
       {1.9044475142647231e-06, -7.407881955368965e-06, 0.14286299968248808,
        -0.0857155059249267, -0.1800110828131503, 0.13999431222822972,
        0.35714454446553645, 0.2380862733687685, -0.07999505006562019,
        -0.3199949262013171},
       {1.904447514264685e-06, -7.407881955368909e-06, 0.1428629996900759,
        -0.08571550592950795, -0.18001108285018608, 0.13999431225727926,
        0.3571446154104095, 0.2380863172803395, -0.0799950518077254,
        -0.31999493445861454}},
  };
}

TEST(CameraTest, ProjectMatchesOpenCvProjectPoints) {
  for (const OpenCvCamera& c : OpenCvCameras()) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d world(c.world[3 * i], c.world[3 * i + 1], c.world[3 * i + 2]);
      const std::optional<Eigen::Vector2d> pixel = c.camera.Project(world);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_NEAR(pixel->x(), c.pixels[2 * i], 1e-9);
      EXPECT_NEAR(pixel->y(), c.pixels[2 * i + 1], 1e-9);
    }
  }
}

TEST(CameraTest, UndistortMatchesOpenCvUndistortPoints) {
  for (const OpenCvCamera& c : OpenCvCameras()) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d pixel(c.pixels[2 * i], c.pixels[2 * i + 1]);
      const Eigen::Vector2d normalized = c.camera.PixelToNormalized(pixel);
      // Same fixed point as the converged OpenCV iteration ...
      EXPECT_NEAR(normalized.x(), c.undistorted_iter[2 * i], 1e-13);
      EXPECT_NEAR(normalized.y(), c.undistorted_iter[2 * i + 1], 1e-13);
      // ... and within OpenCV's own 5-iteration error of its default call.
      EXPECT_NEAR(normalized.x(), c.undistorted[2 * i], 1e-7);
      EXPECT_NEAR(normalized.y(), c.undistorted[2 * i + 1], 1e-7);
    }
  }
}

TEST(CameraTest, WorldToCameraConvention) {
  const Camera camera = OpenCvCameras()[0].camera;
  const Eigen::Vector3d world(100.0, -50.0, 20.0);
  const Eigen::Vector3d expected =
      camera.cam_from_world_rotation * world + camera.cam_from_world_translation_mm;
  EXPECT_LT((camera.WorldToCamera(world) - expected).norm(), 1e-12);
  EXPECT_LT(camera.WorldToCamera(camera.CenterInWorld()).norm(), 1e-9);
}

TEST(CameraTest, BehindCameraDoesNotProject) {
  const Camera camera = OpenCvCameras()[1].camera;
  const Eigen::Vector3d center = camera.CenterInWorld();
  const Eigen::Vector3d forward = camera.cam_from_world_rotation.row(2).transpose();
  EXPECT_TRUE(camera.Project(center + 100.0 * forward).has_value());
  EXPECT_FALSE(camera.Project(center - 100.0 * forward).has_value());
}

TEST(CameraTest, BackProjectRayPassesThroughPoint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(-1500.0, 1500.0), z(2000.0, 6000.0);
  for (const OpenCvCamera& c : OpenCvCameras()) {
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d in_cam(xy(rng), xy(rng), z(rng));
      const Eigen::Vector3d world = c.camera.cam_from_world_rotation.transpose() *
                                    (in_cam - c.camera.cam_from_world_translation_mm);
      const Eigen::Vector2d pixel = *c.camera.Project(world);
      const Ray3 ray = c.camera.BackProject(pixel);
      EXPECT_NEAR(ray.direction_in_world.norm(), 1.0, 1e-12);
      const Eigen::Vector3d to_point = world - ray.origin_in_world;
      const double s = to_point.dot(ray.direction_in_world);
      EXPECT_GT(s, 0.0);
      EXPECT_LT((to_point - s * ray.direction_in_world).norm(), 1e-6);
    }
  }
}

TEST(CameraTest, UndistortPixelRemovesDistortion) {
  Camera camera = OpenCvCameras()[0].camera;
  const Eigen::Vector3d world(-1451.1, -1222.3, 935.2);
  const Eigen::Vector2d distorted = *camera.Project(world);
  const Eigen::Matrix<double, 3, 4> projection = camera.ProjectionMatrix();
  const Eigen::Vector3d homogeneous = projection * world.homogeneous();
  const Eigen::Vector2d expected = homogeneous.hnormalized();
  EXPECT_LT((camera.UndistortPixel(distorted) - expected).norm(), 1e-9);
  camera.distortion = {0, 0, 0, 0, 0};
  EXPECT_FALSE(camera.HasDistortion());
  EXPECT_LT((*camera.Project(world) - expected).norm(), 1e-9);
}

TEST(CameraTest, InImage) {
  Camera camera;
  camera.width_px = 100;
  camera.height_px = 50;
  EXPECT_TRUE(camera.InImage({0.0, 0.0}));
  EXPECT_TRUE(camera.InImage({99.4, 49.4}));
  EXPECT_FALSE(camera.InImage({99.6, 10.0}));
  EXPECT_FALSE(camera.InImage({-0.6, 10.0}));
  EXPECT_FALSE(camera.InImage({5.0, 5.0}, 10.0));
  EXPECT_TRUE(camera.InImage({20.0, 20.0}, 10.0));
}

TEST(CameraTest, ProjectionJacobianMatchesNumericalDifferentiation) {
  for (const OpenCvCamera& c : OpenCvCameras()) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d world(c.world[3 * i], c.world[3 * i + 1], c.world[3 * i + 2]);
      Eigen::Vector2d pixel;
      Eigen::Matrix<double, 2, 3> jacobian;
      ASSERT_TRUE(c.camera.ProjectWithJacobian(world, &pixel, &jacobian));
      EXPECT_LT((pixel - *c.camera.Project(world)).norm(), 1e-12);
      const double h = 1e-3;  // mm; central differences, error O(h^2)
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d step = Eigen::Vector3d::Unit(k) * h;
        const Eigen::Vector2d numeric =
            (*c.camera.Project(world + step) - *c.camera.Project(world - step)) / (2 * h);
        EXPECT_LT((jacobian.col(k) - numeric).norm(), 1e-7) << "column " << k;
      }
    }
  }
}

TEST(CameraTest, DistortJacobianMatchesNumericalDifferentiation) {
  const Camera camera = OpenCvCameras()[1].camera;
  for (const Eigen::Vector2d& point :
       {Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(-0.4, 0.3),
        Eigen::Vector2d(0.0, 0.0)}) {
    const Eigen::Matrix2d jacobian = camera.DistortJacobian(point);
    const double h = 1e-6;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d step = Eigen::Vector2d::Unit(k) * h;
      const Eigen::Vector2d numeric =
          (camera.Distort(point + step) - camera.Distort(point - step)) / (2 * h);
      EXPECT_LT((jacobian.col(k) - numeric).norm(), 1e-8);
    }
  }
}

TEST(CameraTest, UndistortInvertsDistortOnRandomPoints) {
  const Camera camera = OpenCvCameras()[0].camera;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d point(coordinate(rng), coordinate(rng));
    EXPECT_LT((camera.Undistort(camera.Distort(point)) - point).norm(), 1e-12);
  }
}

TEST(CameraFromProjectionTest, RecoversIntrinsicsAndPose) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Camera truth;
    truth.K << 1200.0 + 400.0 * unit(rng), 2.0 * unit(rng), 640.0 + 50.0 * unit(rng), 0.0,
        1200.0 + 400.0 * unit(rng), 512.0 + 50.0 * unit(rng), 0.0, 0.0, 1.0;
    truth.cam_from_world_rotation =
        RotationFromRodrigues(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 2.5);
    truth.cam_from_world_translation_mm =
        Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 3000.0 +
        Eigen::Vector3d(0, 0, 4000);
    // Any non-zero scale, including a negative one, is the same camera.
    const double scale = (i % 2 == 0 ? 1.0 : -1.0) * (0.001 + 10.0 * std::abs(unit(rng)));
    const Camera decomposed = CameraFromProjection(scale * truth.ProjectionMatrix());
    EXPECT_LT((decomposed.K - truth.K).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LT((decomposed.cam_from_world_rotation - truth.cam_from_world_rotation).norm(),
              1e-10);
    EXPECT_LT(
        (decomposed.cam_from_world_translation_mm - truth.cam_from_world_translation_mm)
            .norm(),
        1e-7);
    EXPECT_NEAR(decomposed.cam_from_world_rotation.determinant(), 1.0, 1e-12);
    EXPECT_FALSE(decomposed.HasDistortion());
  }
}

TEST(CameraFromProjectionTest, HandMadeMatrix) {
  // P = K [I | t] with K = [[1000, 0, 500], [0, 1000, 400], [0, 0, 1]], t = (10, 20,
  // 3000).
  Eigen::Matrix<double, 3, 4> projection;
  projection << 1000, 0, 500, 1000 * 10 + 500 * 3000, 0, 1000, 400,
      1000 * 20 + 400 * 3000, 0, 0, 1, 3000;
  const Camera camera = CameraFromProjection(projection);
  EXPECT_NEAR(camera.K(0, 0), 1000.0, 1e-9);
  EXPECT_NEAR(camera.K(1, 1), 1000.0, 1e-9);
  EXPECT_NEAR(camera.K(0, 2), 500.0, 1e-9);
  EXPECT_NEAR(camera.K(1, 2), 400.0, 1e-9);
  EXPECT_NEAR(camera.K(0, 1), 0.0, 1e-9);
  EXPECT_LT((camera.cam_from_world_rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((camera.cam_from_world_translation_mm - Eigen::Vector3d(10, 20, 3000)).norm(),
            1e-9);
}

}  // namespace
}  // namespace skeltrack
