#include "core/io/capture.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/util/error.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path ScratchDir(const std::string& name) {
  const fs::path dir = fs::path(SKELTRACK_TEST_TMP_DIR) / "io_capture_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

const char kCaptureToml[] = R"(format = "skeltrack-capture"
version = 1
name = "karate_01"
frame_rate = 100.0             # Hz
units = "mm"
calibration = "calibration.toml"
centroids = "centroids.csv"
)";

const char kCalibrationToml[] = R"([cam_0]
name = "cam_0"
size = [1280, 1024]
matrix = [[1400.0, 0.0, 640.0], [0.0, 1400.0, 512.0], [0.0, 0.0, 1.0]]
distortions = [0.0, 0.0, 0.0, 0.0, 0.0]
rotation = [0.1, -2.3, 0.05]
translation = [120.0, 900.0, 5200.0]

[cam_3]
name = "cam_3"
size = [1280, 1024]
matrix = [[1300.0, 0.5, 630.0], [0.0, 1310.0, 500.0], [0.0, 0.0, 1.0]]
distortions = [-0.2, 0.05, 0.001, -0.002, 0.01]
rotation = [0.0, 0.0, 0.0]
translation = [0.0, 0.0, 3000.0]

[metadata]
adjusted = true
error = 0.31
)";

const char kCentroidsCsv[] = R"(frame,camera,x,y
0,cam_0,512.31,400.12
0,cam_0,733.02,128.55
0,cam_3,90.40,611.87
)";

// Writes a capture directory from the spec's example texts, with overrides.
fs::path MakeCapture(const std::string& name, const std::string& capture = kCaptureToml,
                     const std::string& calibration = kCalibrationToml,
                     const std::string& centroids = kCentroidsCsv) {
  const fs::path dir = ScratchDir(name);
  WriteText(dir / "capture.toml", capture);
  WriteText(dir / "calibration.toml", calibration);
  WriteText(dir / "centroids.csv", centroids);
  return dir;
}

// Runs `load` and returns the InputError it must throw.
template <typename F>
InputError ExpectInputError(F load) {
  try {
    load();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", 0, "", "");
}

TEST(CaptureTest, LoadsTheSpecExample) {
  const Capture capture = LoadCapture(MakeCapture("spec"));
  EXPECT_EQ(capture.name, "karate_01");
  EXPECT_DOUBLE_EQ(capture.frame_rate_hz, 100.0);
  ASSERT_EQ(capture.NumCameras(), 2);
  EXPECT_EQ(capture.CameraIndex("cam_3"), 1);
  EXPECT_EQ(capture.CameraIndex("cam_9"), -1);
  const Camera& cam0 = capture.cameras[0];
  EXPECT_EQ(cam0.name, "cam_0");
  EXPECT_EQ(cam0.width_px, 1280);
  EXPECT_EQ(cam0.height_px, 1024);
  EXPECT_DOUBLE_EQ(cam0.K(0, 0), 1400.0);
  EXPECT_DOUBLE_EQ(cam0.K(1, 2), 512.0);
  EXPECT_LT((cam0.cam_from_world_rotation -
             RotationFromRodrigues(Eigen::Vector3d(0.1, -2.3, 0.05)))
                .norm(),
            1e-15);
  EXPECT_EQ(cam0.cam_from_world_translation_mm, Eigen::Vector3d(120.0, 900.0, 5200.0));
  const Camera& cam3 = capture.cameras[1];
  EXPECT_DOUBLE_EQ(cam3.K(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(cam3.distortion[0], -0.2);
  EXPECT_DOUBLE_EQ(cam3.distortion[4], 0.01);
  ASSERT_EQ(capture.NumFrames(), 1);
  ASSERT_EQ(capture.frames[0][0].size(), 2u);
  EXPECT_EQ(capture.frames[0][0][1], Eigen::Vector2d(733.02, 128.55));
  ASSERT_EQ(capture.frames[0][1].size(), 1u);
  EXPECT_EQ(capture.frames[0][1][0], Eigen::Vector2d(90.40, 611.87));
}

TEST(CaptureTest, RowsInAnyOrderAndFramesSpanToTheLast) {
  const Capture capture = LoadCapture(MakeCapture("order", kCaptureToml, kCalibrationToml,
                                                  "frame,camera,x,y\n"
                                                  "7,cam_3,1,2\n"
                                                  "2,cam_0,3,4\n"
                                                  "7,cam_0,5,6\n"
                                                  "2,cam_0,7,8\n"));
  ASSERT_EQ(capture.NumFrames(), 8);
  EXPECT_TRUE(capture.frames[0][0].empty());
  EXPECT_TRUE(capture.frames[5][1].empty());
  ASSERT_EQ(capture.frames[2][0].size(), 2u);
  EXPECT_EQ(capture.frames[2][0][0], Eigen::Vector2d(3, 4));  // file order kept
  EXPECT_EQ(capture.frames[2][0][1], Eigen::Vector2d(7, 8));
  EXPECT_EQ(capture.frames[7][1][0], Eigen::Vector2d(1, 2));
}

TEST(CaptureTest, OptionalRadiusColumnAndExtraColumnsAccepted) {
  const Capture capture =
      LoadCapture(MakeCapture("radius", kCaptureToml, kCalibrationToml,
                              "frame,camera,x,y,radius,quality\n"
                              "0,cam_0,1.5,2.5,3.0,good\n"
                              "1,cam_3,4.5,5.5,,\n"));
  ASSERT_EQ(capture.NumFrames(), 2);
  EXPECT_EQ(capture.frames[0][0][0], Eigen::Vector2d(1.5, 2.5));
  EXPECT_EQ(capture.frames[1][1][0], Eigen::Vector2d(4.5, 5.5));
}

TEST(CaptureTest, CameraWithoutCentroidsIsKept) {
  const fs::path dir = MakeCapture("silent", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n3,cam_0,1,2\n");
  testing::internal::CaptureStderr();
  const Capture capture = LoadCapture(dir);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("camera 'cam_3' reports no centroid"), std::string::npos) << log;
  ASSERT_EQ(capture.NumCameras(), 2);
  ASSERT_EQ(capture.NumFrames(), 4);
  for (const auto& frame : capture.frames) EXPECT_TRUE(frame[1].empty());
}

TEST(CaptureTest, MetresAreConvertedOnce) {
  std::string capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("\"mm\""), 4, "\"m\"");
  std::string calibration = kCalibrationToml;
  calibration.replace(calibration.find("[120.0, 900.0, 5200.0]"), 22, "[0.12, 0.9, 5.2]");
  calibration.replace(calibration.find("[0.0, 0.0, 3000.0]"), 18, "[0.0, 0.0, 3]");
  const Capture capture = LoadCapture(MakeCapture("metres", capture_toml, calibration));
  EXPECT_LT((capture.cameras[0].cam_from_world_translation_mm -
             Eigen::Vector3d(120.0, 900.0, 5200.0))
                .norm(),
            1e-9);
  EXPECT_LT(
      (capture.cameras[1].cam_from_world_translation_mm - Eigen::Vector3d(0, 0, 3000))
          .norm(),
      1e-9);
  // Pixels are not lengths: untouched.
  EXPECT_EQ(capture.frames[0][1][0], Eigen::Vector2d(90.40, 611.87));
}

TEST(CaptureTest, CamerasKeepFileOrder) {
  std::string calibration;
  for (int i : {2, 10, 1}) {
    calibration +=
        "[cam_" + std::to_string(i) + "]\nname = \"c" + std::to_string(i) +
        "\"\nsize = [640, 480]\nmatrix = [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\n"
        "distortions = [0, 0, 0, 0]\nrotation = [0, 0, 0]\n"
        "translation = [0, 0, " +
        std::to_string(1000 * i) + "]\n";
  }
  const Capture capture = LoadCapture(MakeCapture("file_order", kCaptureToml, calibration,
                                                  "frame,camera,x,y\n0,c10,1,1\n"));
  ASSERT_EQ(capture.NumCameras(), 3);
  EXPECT_EQ(capture.cameras[0].name, "c2");
  EXPECT_EQ(capture.cameras[1].name, "c10");
  EXPECT_EQ(capture.cameras[2].name, "c1");
  EXPECT_EQ(capture.cameras[1].cam_from_world_translation_mm.z(), 10000.0);
  EXPECT_FALSE(capture.cameras[0].HasDistortion());  // 4 coefficients accepted
}

TEST(CaptureTest, ProjectionMatrixCameraIsDecomposed) {
  Camera truth;
  truth.K << 1500.0, 0.0, 700.0, 0.0, 1480.0, 520.0, 0.0, 0.0, 1.0;
  truth.cam_from_world_rotation = RotationFromRodrigues(Eigen::Vector3d(0.3, -1.9, 0.4));
  truth.cam_from_world_translation_mm = Eigen::Vector3d(-150.0, 820.0, 4700.0);
  // Written in metres and scaled by an arbitrary negative factor, as a
  // projection matrix may be.
  Eigen::Matrix<double, 3, 4> p = truth.ProjectionMatrix();
  p.col(3) /= 1000.0;
  p *= -0.25;
  std::string rows;
  for (int r = 0; r < 3; ++r) {
    rows += r == 0 ? "[" : ", [";
    for (int c = 0; c < 4; ++c) rows += (c ? ", " : "") + fmt::format("{}", p(r, c));
    rows += "]";
  }
  const std::string calibration =
      "[elite_1]\nname = \"elite_1\"\nsize = [1024, 1024]\nprojection = [" + rows + "]\n";
  std::string capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("\"mm\""), 4, "\"m\"");
  const Capture capture = LoadCapture(MakeCapture("projection", capture_toml, calibration,
                                                  "frame,camera,x,y\n0,elite_1,1,2\n"));
  ASSERT_EQ(capture.NumCameras(), 1);
  const Camera& camera = capture.cameras[0];
  EXPECT_LT((camera.K - truth.K).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((camera.cam_from_world_rotation - truth.cam_from_world_rotation).norm(),
            1e-9);
  EXPECT_LT(
      (camera.cam_from_world_translation_mm - truth.cam_from_world_translation_mm).norm(),
      1e-6);
  EXPECT_FALSE(camera.HasDistortion());
  EXPECT_EQ(camera.width_px, 1024);
}

Capture SampleCapture() {
  Capture capture;
  capture.name = "round \"trip\"";
  capture.frame_rate_hz = 119.88;
  for (int i = 0; i < 3; ++i) {
    Camera camera;
    camera.name = "cam_" + std::to_string(i);
    camera.width_px = 1920 + i;
    camera.height_px = 1080 - i;
    camera.K << 1400.25 + i, 0.125 * i, 960.5, 0.0, 1399.75, 540.0 - i, 0.0, 0.0, 1.0;
    camera.distortion = {-0.2 + 0.01 * i, 0.07, 0.0011, -0.0007, 0.003 * i};
    camera.cam_from_world_rotation =
        RotationFromRodrigues(Eigen::Vector3d(0.1 * i, -2.3 + i, 0.05 + 0.3 * i));
    camera.cam_from_world_translation_mm =
        Eigen::Vector3d(120.0 * i, 900.0, 5200.0 + 1e-7);
    capture.cameras.push_back(camera);
  }
  capture.frames.assign(6, std::vector<CameraCentroids>(3));
  capture.frames[0][0] = {{512.31, 400.12}, {733.0000000001, 128.55}};
  capture.frames[0][2] = {{90.4, 611.87}};
  capture.frames[3][0] = {{1.0 / 3.0, 2.0 / 3.0}};
  capture.frames[4][2] = {{1919.25, 0.0}};
  // frame 5 left empty on purpose (kept through num_frames); camera 1 sees nothing.
  return capture;
}

TEST(CaptureTest, WriteThenLoadRoundTrip) {
  const fs::path dir = ScratchDir("round_trip") / "nested";
  const Capture original = SampleCapture();
  WriteCapture(dir, original);
  const Capture loaded = LoadCapture(dir);
  EXPECT_EQ(loaded.name, original.name);
  EXPECT_EQ(loaded.frame_rate_hz, original.frame_rate_hz);
  ASSERT_EQ(loaded.NumCameras(), original.NumCameras());
  for (int c = 0; c < original.NumCameras(); ++c) {
    const Camera& a = original.cameras[c];
    const Camera& b = loaded.cameras[c];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.width_px, b.width_px);
    EXPECT_EQ(a.height_px, b.height_px);
    EXPECT_EQ(a.K, b.K);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_EQ(a.cam_from_world_translation_mm, b.cam_from_world_translation_mm);
    // Through the Rodrigues vector: equal to rounding.
    EXPECT_LT((a.cam_from_world_rotation - b.cam_from_world_rotation).norm(), 1e-14);
  }
  ASSERT_EQ(loaded.NumFrames(), original.NumFrames());
  for (int f = 0; f < original.NumFrames(); ++f) {
    for (int c = 0; c < original.NumCameras(); ++c) {
      EXPECT_EQ(loaded.frames[f][c], original.frames[f][c])
          << "frame " << f << " camera " << c;
    }
  }
  // Writing again over the same directory gives the same files.
  WriteCapture(dir, loaded);
  const Capture again = LoadCapture(dir);
  EXPECT_EQ(again.frames, loaded.frames);
}

TEST(CaptureTest, WriteRefusesUnwritableInput) {
  const fs::path dir = ScratchDir("bad_write");
  Capture capture = SampleCapture();
  capture.cameras[1].name = "a,b";
  EXPECT_EQ(ExpectInputError([&] { WriteCapture(dir, capture); }).field(),
            "cameras[1].name");
  capture = SampleCapture();
  capture.frames[3][0][0].x() = std::nan("");
  EXPECT_EQ(ExpectInputError([&] { WriteCapture(dir, capture); }).field(), "frame 3 x");
  capture = SampleCapture();
  capture.frames[2].resize(2);
  ExpectInputError([&] { WriteCapture(dir, capture); });
  EXPECT_FALSE(fs::exists(dir / "capture.toml"));  // nothing half-written
}

TEST(CalibrationTest, WriteThenLoad) {
  const fs::path path = ScratchDir("calibration") / "calibration.toml";
  const std::vector<Camera> cameras = SampleCapture().cameras;
  WriteCalibration(path, cameras);
  const std::vector<Camera> loaded = LoadCalibration(path);
  ASSERT_EQ(loaded.size(), cameras.size());
  EXPECT_EQ(loaded[2].K, cameras[2].K);
  // mm_per_unit scales translations only.
  const std::vector<Camera> scaled = LoadCalibration(path, 1000.0);
  EXPECT_EQ(scaled[1].cam_from_world_translation_mm,
            cameras[1].cam_from_world_translation_mm * 1000.0);
  EXPECT_EQ(scaled[1].K, cameras[1].K);
}

// --- Errors: each names the file, the line and the field. ---

TEST(CaptureErrorTest, UnknownCamera) {
  const fs::path dir = MakeCapture("unknown_camera", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n0,cam_0,1,2\n1,cam_7,3,4\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "centroids.csv").string());
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "camera");
  EXPECT_NE(std::string(error.what()).find("cam_7"), std::string::npos);
  EXPECT_NE(std::string(error.what()).find("cam_0, cam_3"), std::string::npos);
}

TEST(CaptureErrorTest, NegativeFrame) {
  const fs::path dir = MakeCapture("negative_frame", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n0,cam_0,1,2\n-1,cam_0,3,4\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "frame");
}

TEST(CaptureErrorTest, FractionalFrame) {
  const fs::path dir = MakeCapture("fractional_frame", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n0.5,cam_0,1,2\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "frame");
}

TEST(CaptureErrorTest, AbsurdFrame) {
  const fs::path dir = MakeCapture("absurd_frame", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n99999999999,cam_0,1,2\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "frame");
}

TEST(CaptureErrorTest, NanCentroid) {
  const fs::path dir = MakeCapture("nan", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n0,cam_0,1,2\n0,cam_3,nan,4\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "centroids.csv").string());
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.field(), "x");
}

TEST(CaptureErrorTest, MissingCentroidField) {
  const fs::path dir = MakeCapture("short_row", kCaptureToml, kCalibrationToml,
                                   "frame,camera,x,y\n0,cam_0,1\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.line(), 2);
  EXPECT_EQ(error.field(), "y");
}

TEST(CaptureErrorTest, MissingColumn) {
  const fs::path dir =
      MakeCapture("missing_column", kCaptureToml, kCalibrationToml, "frame,x,y\n0,1,2\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "centroids.csv").string());
  EXPECT_EQ(error.line(), 1);
  EXPECT_EQ(error.field(), "camera");
}

TEST(CaptureErrorTest, NoCentroidsAtAll) {
  const fs::path dir =
      MakeCapture("no_centroids", kCaptureToml, kCalibrationToml, "frame,camera,x,y\n");
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "centroids.csv").string());
  EXPECT_NE(std::string(error.what()).find("no centroids"), std::string::npos);
}

TEST(CaptureErrorTest, MissingRequiredKey) {
  std::string capture_toml = kCaptureToml;
  capture_toml.erase(capture_toml.find("frame_rate"),
                     capture_toml.find("units") - capture_toml.find("frame_rate"));
  const fs::path dir = MakeCapture("missing_key", capture_toml);
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "capture.toml").string());
  EXPECT_EQ(error.field(), "frame_rate");

  std::string calibration = kCalibrationToml;
  calibration.erase(calibration.find("translation = [0.0"),
                    std::string("translation = [0.0, 0.0, 3000.0]\n").size());
  const fs::path dir2 = MakeCapture("missing_translation", kCaptureToml, calibration);
  const InputError error2 = ExpectInputError([&] { LoadCapture(dir2); });
  EXPECT_EQ(error2.file(), (dir2 / "calibration.toml").string());
  EXPECT_EQ(error2.field(), "cam_3.translation");
  EXPECT_EQ(error2.line(), 9);  // the [cam_3] table
}

TEST(CaptureErrorTest, WrongType) {
  std::string capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("100.0"), 5, "\"fast\"");
  const fs::path dir = MakeCapture("wrong_type", capture_toml);
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.line(), 4);
  EXPECT_EQ(error.field(), "frame_rate");
  EXPECT_NE(std::string(error.what()).find("expected a number, found a string"),
            std::string::npos);

  std::string calibration = kCalibrationToml;
  calibration.replace(calibration.find("[0.1, -2.3, 0.05]"), 17, "[0.1, \"x\", 0.05]");
  const InputError error2 = ExpectInputError(
      [&] { LoadCapture(MakeCapture("wrong_type2", kCaptureToml, calibration)); });
  EXPECT_EQ(error2.line(), 6);
  EXPECT_EQ(error2.field(), "cam_0.rotation[1]");

  calibration = kCalibrationToml;
  calibration.replace(calibration.find("[1280, 1024]"), 12, "[1280]");
  const InputError error3 = ExpectInputError(
      [&] { LoadCapture(MakeCapture("wrong_size", kCaptureToml, calibration)); });
  EXPECT_EQ(error3.line(), 3);
  EXPECT_EQ(error3.field(), "cam_0.size");
}

TEST(CaptureErrorTest, TomlSyntaxErrorCarriesTheLine) {
  std::string calibration = kCalibrationToml;
  calibration.replace(calibration.find("matrix = [[1300.0"), 17, "matrix = [[1300.0,,");
  const fs::path dir = MakeCapture("syntax", kCaptureToml, calibration);
  const InputError error = ExpectInputError([&] { LoadCapture(dir); });
  EXPECT_EQ(error.file(), (dir / "calibration.toml").string());
  EXPECT_EQ(error.line(), 12);
  EXPECT_NE(std::string(error.what()).find("TOML syntax error"), std::string::npos);
}

TEST(CaptureErrorTest, BadValues) {
  std::string capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("\"mm\""), 4, "\"inch\"");
  EXPECT_EQ(
      ExpectInputError([&] { LoadCapture(MakeCapture("units", capture_toml)); }).field(),
      "units");

  capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("skeltrack-capture"), 17, "other-capture");
  EXPECT_EQ(
      ExpectInputError([&] { LoadCapture(MakeCapture("format", capture_toml)); }).field(),
      "format");

  capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("version = 1"), 11, "version = 2");
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(MakeCapture("version", capture_toml));
            }).field(),
            "version");

  capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("100.0"), 5, "-5.0");
  EXPECT_EQ(
      ExpectInputError([&] { LoadCapture(MakeCapture("rate", capture_toml)); }).line(),
      4);

  capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("calibration.toml"), 16, "missing.toml");
  const InputError missing =
      ExpectInputError([&] { LoadCapture(MakeCapture("missing_file", capture_toml)); });
  EXPECT_NE(missing.file().find("missing.toml"), std::string::npos);

  std::string calibration = kCalibrationToml;
  calibration.replace(calibration.find("name = \"cam_3\""), 14, "name = \"cam_0\"");
  const InputError duplicate = ExpectInputError(
      [&] { LoadCapture(MakeCapture("duplicate", kCaptureToml, calibration)); });
  EXPECT_EQ(duplicate.field(), "cam_3.name");

  calibration = kCalibrationToml;
  calibration.replace(calibration.find("[0.0, 1310.0, 500.0]"), 20,
                      "[0.0, -1310.0, 500.0]");
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(MakeCapture("focal", kCaptureToml, calibration));
            }).field(),
            "cam_3.matrix");

  calibration = kCalibrationToml;
  calibration.replace(calibration.find("[-0.2, 0.05, 0.001, -0.002, 0.01]"), 33,
                      "[-0.2]");
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(MakeCapture("distortions", kCaptureToml, calibration));
            }).field(),
            "cam_3.distortions");

  capture_toml = kCaptureToml;
  capture_toml.replace(capture_toml.find("\"mm\""), 4, "\"m\"");
  calibration = kCalibrationToml;
  calibration.replace(calibration.find("[120.0, 900.0, 5200.0]"), 22, "[1e306, 0, 0]");
  const InputError huge = ExpectInputError(
      [&] { LoadCapture(MakeCapture("huge_translation", capture_toml, calibration)); });
  EXPECT_EQ(huge.field(), "cam_0.translation");
  EXPECT_EQ(huge.line(), 7);

  calibration = kCalibrationToml;
  calibration.replace(calibration.find("[0.1, -2.3, 0.05]"), 17, "[1e300, 1e300, 0]");
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(MakeCapture("huge_rotation", kCaptureToml, calibration));
            }).field(),
            "cam_0.rotation");

  const InputError no_cameras = ExpectInputError([&] {
    LoadCapture(MakeCapture("no_cameras", kCaptureToml, "[metadata]\nx = 1\n"));
  });
  EXPECT_NE(std::string(no_cameras.what()).find("no camera"), std::string::npos);
}

TEST(CaptureErrorTest, BadProjection) {
  const std::string both =
      "[p]\nsize = [10, 10]\nprojection = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5]]\n"
      "matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n";
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(
                  MakeCapture("both", kCaptureToml, both, "frame,camera,x,y\n0,p,1,1\n"));
            }).field(),
            "p.matrix");
  const std::string singular =
      "[p]\nsize = [10, 10]\nprojection = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 5]]\n";
  const InputError error = ExpectInputError([&] {
    LoadCapture(
        MakeCapture("singular", kCaptureToml, singular, "frame,camera,x,y\n0,p,1,1\n"));
  });
  EXPECT_EQ(error.field(), "p.projection");
  EXPECT_EQ(error.line(), 3);
  const std::string short_row =
      "[p]\nsize = [10, 10]\nprojection = [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 5]]\n";
  EXPECT_EQ(ExpectInputError([&] {
              LoadCapture(MakeCapture("short_row_p", kCaptureToml, short_row,
                                      "frame,camera,x,y\n0,p,1,1\n"));
            }).field(),
            "p.projection[1]");
}

}  // namespace
}  // namespace skeltrack
