#include "core/io/capture.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/io/toml_reader.h"
#include "core/util/atomic_file.h"
#include "core/util/csv.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

// A frame index above this is taken for a typo rather than a capture (33
// minutes at 1 kHz, 5.5 hours at 100 Hz): the capture is dense in frames, so
// one stray row would otherwise allocate without bound.
constexpr long long kMaxFrameIndex = 2'000'000;

// Translations beyond this (mm, 1000 km) are junk, and would overflow later.
constexpr double kMaxTranslationMm = 1e9;

double MmPerUnit(const TomlReader& toml, const toml::node& node) {
  const std::string units = toml.String(node, "units");
  if (units == "mm") return 1.0;
  if (units == "m") return 1000.0;
  toml.Fail(node, "units", fmt::format("unknown units '{}' (\"mm\" or \"m\")", units));
}

// Camera tables in file order (toml++ keeps keys sorted, and "cam_10" sorts
// before "cam_2"), skipping [metadata].
std::vector<std::pair<std::string, const toml::node*>> CameraTablesInFileOrder(
    const toml::table& root) {
  std::vector<std::pair<std::string, const toml::node*>> tables;
  for (const auto& [key, node] : root) {
    if (key.str() == "metadata") continue;
    tables.emplace_back(std::string(key.str()), &node);
  }
  std::stable_sort(tables.begin(), tables.end(), [](const auto& a, const auto& b) {
    const toml::source_position pa = a.second->source().begin;
    const toml::source_position pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  return tables;
}

Camera ReadCamera(const TomlReader& toml, const std::string& key, const toml::node& node,
                  double mm_per_unit) {
  const toml::table& table = toml.Table(node, key);
  const std::string prefix = key + ".";
  Camera camera;
  camera.name = key;
  if (const toml::node* name = table.get("name")) {
    camera.name = toml.String(*name, prefix + "name");
    if (camera.name.empty()) toml.Fail(*name, prefix + "name", "camera name is empty");
  }

  const toml::node& size = toml.Require(table, "size", prefix + "size");
  const std::vector<double> width_height = toml.NumberArray(size, prefix + "size", 2);
  for (double v : width_height) {
    if (!(v >= 1.0 && v <= 1e6) || v != std::floor(v)) {
      toml.Fail(size, prefix + "size", "width and height must be positive whole pixels");
    }
  }
  camera.width_px = static_cast<int>(width_height[0]);
  camera.height_px = static_cast<int>(width_height[1]);

  const toml::node* projection = table.get("projection");
  if (projection != nullptr) {
    for (const char* other : {"matrix", "distortions", "rotation", "translation"}) {
      if (table.get(other) != nullptr) {
        toml.Fail(*table.get(other), prefix + other,
                  "a camera gives either `projection` or matrix/distortions/rotation/"
                  "translation, not both");
      }
    }
    Eigen::Matrix<double, 3, 4> p = toml.Matrix(*projection, prefix + "projection", 3, 4);
    const Eigen::Matrix3d m = p.leftCols<3>();
    if (!(std::abs(m.determinant()) > 1e-12 * std::pow(m.norm(), 3))) {
      toml.Fail(*projection, prefix + "projection",
                "singular projection matrix (its left 3x3 block has no inverse)");
    }
    // Scaling the translation column scales t (P = K [R | t]) from units to mm.
    p.col(3) *= mm_per_unit;
    if (!p.allFinite()) {
      toml.Fail(*projection, prefix + "projection",
                "projection matrix values are too large");
    }
    const Camera decomposed = CameraFromProjection(p);
    if (!decomposed.cam_from_world_translation_mm.allFinite() ||
        decomposed.cam_from_world_translation_mm.norm() > kMaxTranslationMm ||
        !decomposed.K.allFinite()) {
      toml.Fail(
          *projection, prefix + "projection",
          "projection matrix decomposes into an unusable camera (translation beyond "
          "1000 km or non-finite intrinsics)");
    }
    camera.K = decomposed.K;
    camera.cam_from_world_rotation = decomposed.cam_from_world_rotation;
    camera.cam_from_world_translation_mm = decomposed.cam_from_world_translation_mm;
    return camera;
  }

  const toml::node& matrix = toml.Require(table, "matrix", prefix + "matrix");
  camera.K = toml.Matrix(matrix, prefix + "matrix", 3, 3);
  if (camera.K(1, 0) != 0.0 || camera.K(2, 0) != 0.0 || camera.K(2, 1) != 0.0 ||
      camera.K(2, 2) != 1.0) {
    toml.Fail(matrix, prefix + "matrix",
              "camera matrix must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
  }
  if (!(camera.K(0, 0) > 0.0 && camera.K(1, 1) > 0.0)) {
    toml.Fail(matrix, prefix + "matrix", "focal lengths fx and fy must be positive");
  }

  const toml::node& distortions =
      toml.Require(table, "distortions", prefix + "distortions");
  const std::vector<double> coefficients =
      toml.NumberArray(distortions, prefix + "distortions");
  if (coefficients.size() < 4) {
    toml.Fail(distortions, prefix + "distortions",
              fmt::format("expected OpenCV k1 k2 p1 p2 [k3], found {} numbers",
                          coefficients.size()));
  }
  for (size_t i = 5; i < coefficients.size(); ++i) {
    if (coefficients[i] != 0.0) {
      toml.Fail(distortions, prefix + "distortions",
                fmt::format("only OpenCV's k1 k2 p1 p2 k3 model is supported "
                            "(coefficient {} is not zero)",
                            i + 1));
    }
  }
  for (size_t i = 0; i < std::min<size_t>(5, coefficients.size()); ++i) {
    camera.distortion[i] = coefficients[i];
  }

  const toml::node& rotation = toml.Require(table, "rotation", prefix + "rotation");
  const toml::array* rotation_array = rotation.as_array();
  if (rotation_array != nullptr && rotation_array->size() == 3 &&
      rotation_array->get(0)->is_array()) {
    // A 3x3 rotation matrix (some tools write that instead of Rodrigues).
    const Eigen::Matrix3d r = toml.Matrix(rotation, prefix + "rotation", 3, 3);
    if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        r.determinant() < 0.0) {
      toml.Fail(rotation, prefix + "rotation", "rotation matrix is not orthonormal");
    }
    camera.cam_from_world_rotation = RotationFromRodrigues(RodriguesFromRotation(r));
  } else {
    const std::vector<double> r = toml.NumberArray(rotation, prefix + "rotation", 3);
    const Eigen::Vector3d rodrigues(r[0], r[1], r[2]);
    if (!(rodrigues.norm() < 1e6)) {
      toml.Fail(rotation, prefix + "rotation", "Rodrigues vector is too large (rad)");
    }
    camera.cam_from_world_rotation = RotationFromRodrigues(rodrigues);
  }

  const toml::node& translation =
      toml.Require(table, "translation", prefix + "translation");
  const std::vector<double> t = toml.NumberArray(translation, prefix + "translation", 3);
  camera.cam_from_world_translation_mm = Eigen::Vector3d(t[0], t[1], t[2]) * mm_per_unit;
  if (!(camera.cam_from_world_translation_mm.norm() <= kMaxTranslationMm)) {
    toml.Fail(translation, prefix + "translation", "translation is beyond 1000 km");
  }
  return camera;
}

void CheckWritableName(const std::filesystem::path& path, const std::string& field,
                       const std::string& name) {
  if (name.empty() || name.find_first_of(",\"\n\r") != std::string::npos ||
      name.front() == '#' || name.front() == ' ' || name.back() == ' ') {
    throw InputError(
        path.string(), 0, field,
        fmt::format("name '{}' cannot be written: it must be non-empty, without "
                    "commas, quotes, line breaks, surrounding blanks or a leading "
                    "'#'",
                    name));
  }
}

void CheckFinite(const std::filesystem::path& path, const std::string& field,
                 double value) {
  if (!std::isfinite(value)) {
    throw InputError(path.string(), 0, field, "value is not finite (nan or inf)");
  }
}

std::string MatrixRowsToml(const Eigen::MatrixXd& matrix) {
  std::string text = "[";
  for (int r = 0; r < matrix.rows(); ++r) {
    text += r == 0 ? "[" : ", [";
    for (int c = 0; c < matrix.cols(); ++c) {
      if (c > 0) text += ", ";
      text += TomlDouble(matrix(r, c));
    }
    text += "]";
  }
  return text + "]";
}

std::string VectorToml(std::initializer_list<double> values) {
  std::string text = "[";
  bool first = true;
  for (double v : values) {
    if (!first) text += ", ";
    text += TomlDouble(v);
    first = false;
  }
  return text + "]";
}

}  // namespace

int Capture::CameraIndex(const std::string& name) const {
  for (int i = 0; i < NumCameras(); ++i) {
    if (cameras[i].name == name) return i;
  }
  return -1;
}

std::vector<Camera> LoadCalibration(const std::filesystem::path& path,
                                    double mm_per_unit) {
  CHECK(mm_per_unit > 0.0);
  const TomlReader toml(path);
  std::vector<Camera> cameras;
  std::set<std::string> names;
  for (const auto& [key, node] : CameraTablesInFileOrder(toml.root())) {
    Camera camera = ReadCamera(toml, key, *node, mm_per_unit);
    if (!names.insert(camera.name).second) {
      toml.Fail(*node, key + ".name",
                fmt::format("camera name '{}' is used twice", camera.name));
    }
    cameras.push_back(std::move(camera));
  }
  if (cameras.empty()) toml.Fail(0, "", "no camera tables in the calibration");
  return cameras;
}

void WriteCalibration(const std::filesystem::path& path,
                      const std::vector<Camera>& cameras) {
  std::string text =
      "# skeltrack calibration (anipose layout): x_cam = R(rotation) x_world + "
      "translation,\n"
      "# rotation a Rodrigues vector (rad), translation in mm, OpenCV k1 k2 p1 p2 k3.\n";
  std::set<std::string> names;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& camera = cameras[i];
    const std::string field = fmt::format("cameras[{}]", i);
    CheckWritableName(path, field + ".name", camera.name);
    if (!names.insert(camera.name).second) {
      throw InputError(path.string(), 0, field + ".name",
                       fmt::format("camera name '{}' is used twice", camera.name));
    }
    for (int k = 0; k < 9; ++k) CheckFinite(path, field + ".matrix", camera.K(k));
    for (double d : camera.distortion) CheckFinite(path, field + ".distortions", d);
    for (int k = 0; k < 9; ++k) {
      CheckFinite(path, field + ".rotation", camera.cam_from_world_rotation(k));
    }
    for (int k = 0; k < 3; ++k) {
      CheckFinite(path, field + ".translation", camera.cam_from_world_translation_mm(k));
    }
    const Eigen::Vector3d rodrigues =
        RodriguesFromRotation(camera.cam_from_world_rotation);
    const Eigen::Vector3d& t = camera.cam_from_world_translation_mm;
    const auto& d = camera.distortion;
    text += fmt::format("\n[cam_{}]\nname = {}\nsize = [{}, {}]\nmatrix = {}\n", i,
                        TomlQuote(camera.name), camera.width_px, camera.height_px,
                        MatrixRowsToml(camera.K));
    text += fmt::format("distortions = {}\nrotation = {}\ntranslation = {}\n",
                        VectorToml({d[0], d[1], d[2], d[3], d[4]}),
                        VectorToml({rodrigues.x(), rodrigues.y(), rodrigues.z()}),
                        VectorToml({t.x(), t.y(), t.z()}));
  }
  WriteFileAtomically(path, text);
}

Capture LoadCapture(const std::filesystem::path& dir) {
  const std::filesystem::path capture_path = dir / "capture.toml";
  const TomlReader toml(capture_path);
  const toml::table& root = toml.root();

  const toml::node& format = toml.Require(root, "format", "format");
  if (toml.String(format, "format") != "skeltrack-capture") {
    toml.Fail(format, "format",
              fmt::format("expected \"skeltrack-capture\", found \"{}\"",
                          toml.String(format, "format")));
  }
  const toml::node& version = toml.Require(root, "version", "version");
  if (toml.Integer(version, "version") != 1) {
    toml.Fail(version, "version",
              fmt::format("unsupported capture format version {} (this reader knows 1)",
                          toml.Integer(version, "version")));
  }

  Capture capture;
  capture.name = dir.filename().string();
  if (capture.name.empty()) capture.name = dir.parent_path().filename().string();
  if (const toml::node* name = root.get("name"))
    capture.name = toml.String(*name, "name");

  const toml::node& frame_rate = toml.Require(root, "frame_rate", "frame_rate");
  capture.frame_rate_hz = toml.Number(frame_rate, "frame_rate");
  if (!(capture.frame_rate_hz > 0.0)) {
    toml.Fail(frame_rate, "frame_rate", "frame rate must be positive (Hz)");
  }
  double mm_per_unit = 1.0;
  if (const toml::node* units = root.get("units")) mm_per_unit = MmPerUnit(toml, *units);
  capture.mm_per_unit = mm_per_unit;

  const std::filesystem::path calibration_path =
      dir / toml.String(toml.Require(root, "calibration", "calibration"), "calibration");
  const std::filesystem::path centroids_path =
      dir / toml.String(toml.Require(root, "centroids", "centroids"), "centroids");
  long long declared_frames = -1;
  if (const toml::node* num_frames = root.get("num_frames")) {
    declared_frames = toml.Integer(*num_frames, "num_frames");
    if (declared_frames < 1 || declared_frames > kMaxFrameIndex + 1) {
      toml.Fail(*num_frames, "num_frames",
                fmt::format("must be between 1 and {}", kMaxFrameIndex + 1));
    }
  }

  capture.cameras = LoadCalibration(calibration_path, mm_per_unit);

  const CsvTable table = CsvTable::Read(centroids_path.string());
  const int frame_col = table.RequireColumn("frame");
  const int camera_col = table.RequireColumn("camera");
  const int x_col = table.RequireColumn("x");
  const int y_col = table.RequireColumn("y");
  const std::optional<int> radius_col = table.FindColumn("radius");
  if (table.rows().empty()) {
    throw InputError(table.file(), 0, "", "the capture has no centroids at all");
  }

  struct Centroid {
    int frame;
    int camera;
    Eigen::Vector2d pixel;
  };
  std::vector<Centroid> centroids;
  centroids.reserve(table.rows().size());
  long long max_frame = 0;
  std::string last_name;
  int last_camera = -1;
  for (const CsvTable::Row& row : table.rows()) {
    const long long frame = table.Integer(row, frame_col);
    if (frame < 0) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("negative frame {} (frames are 0-based)", frame));
    }
    if (frame > kMaxFrameIndex) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("frame {} is beyond the largest supported ({})", frame,
                                   kMaxFrameIndex));
    }
    if (declared_frames > 0 && frame >= declared_frames) {
      throw InputError(table.file(), row.line, "frame",
                       fmt::format("frame {} is beyond num_frames = {} of {}", frame,
                                   declared_frames, capture_path.string()));
    }
    const std::string_view name = table.Text(row, camera_col);
    if (name != last_name) {
      last_name = std::string(name);
      last_camera = capture.CameraIndex(last_name);
    }
    if (last_camera < 0) {
      std::string known;
      for (const Camera& camera : capture.cameras) {
        known += (known.empty() ? "" : ", ") + camera.name;
      }
      throw InputError(table.file(), row.line, "camera",
                       fmt::format("unknown camera '{}' (calibration {} has: {})", name,
                                   calibration_path.string(), known));
    }
    const double x = table.Double(row, x_col);
    const double y = table.Double(row, y_col);
    if (radius_col) {
      // Accepted and validated, not stored: skeltrack does not use blob sizes.
      const std::optional<double> radius = table.OptionalDouble(row, *radius_col);
      if (radius && *radius < 0.0) {
        throw InputError(table.file(), row.line, "radius", "negative radius");
      }
    }
    max_frame = std::max(max_frame, frame);
    centroids.push_back({static_cast<int>(frame), last_camera, {x, y}});
  }

  const long long num_frames = std::max(max_frame + 1, declared_frames);
  capture.frames.assign(static_cast<size_t>(num_frames),
                        std::vector<CameraCentroids>(capture.cameras.size()));
  for (const Centroid& centroid : centroids) {
    capture.frames[centroid.frame][centroid.camera].push_back(centroid.pixel);
  }
  for (int c = 0; c < capture.NumCameras(); ++c) {
    const bool seen = std::any_of(capture.frames.begin(), capture.frames.end(),
                                  [c](const auto& frame) { return !frame[c].empty(); });
    if (!seen) {
      LOG(WARNING) << centroids_path.string() << ": camera '" << capture.cameras[c].name
                   << "' reports no centroid in the whole capture";
    }
  }
  return capture;
}

void WriteCapture(const std::filesystem::path& dir, const Capture& capture) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw InputError(
        dir.string(), 0, "",
        fmt::format("cannot create the capture directory: {}", error.message()));
  }
  const std::filesystem::path capture_path = dir / "capture.toml";
  if (!(capture.frame_rate_hz > 0.0) || !std::isfinite(capture.frame_rate_hz)) {
    throw InputError(capture_path.string(), 0, "frame_rate",
                     "frame rate must be positive");
  }
  if (capture.frames.empty()) {
    throw InputError(capture_path.string(), 0, "", "a capture needs at least one frame");
  }
  // Everything is checked before the first file is replaced.
  const std::filesystem::path centroids_path = dir / "centroids.csv";
  for (int f = 0; f < capture.NumFrames(); ++f) {
    const std::vector<CameraCentroids>& frame = capture.frames[f];
    if (frame.size() != capture.cameras.size()) {
      throw InputError(centroids_path.string(), 0, "",
                       fmt::format("frame {} has {} camera entries for {} cameras", f,
                                   frame.size(), capture.cameras.size()));
    }
    for (const CameraCentroids& centroids : frame) {
      for (const Eigen::Vector2d& pixel : centroids) {
        CheckFinite(centroids_path, fmt::format("frame {} x", f), pixel.x());
        CheckFinite(centroids_path, fmt::format("frame {} y", f), pixel.y());
      }
    }
  }
  WriteCalibration(dir / "calibration.toml", capture.cameras);

  WriteFileAtomically(centroids_path, [&](std::ostream& out) {
    out << "frame,camera,x,y\n";
    for (int f = 0; f < capture.NumFrames(); ++f) {
      for (size_t c = 0; c < capture.cameras.size(); ++c) {
        for (const Eigen::Vector2d& pixel : capture.frames[f][c]) {
          out << fmt::format("{},{},{},{}\n", f, capture.cameras[c].name, pixel.x(),
                             pixel.y());
        }
      }
    }
  });

  // Last, so that a capture.toml always names files that exist.
  WriteFileAtomically(
      capture_path,
      fmt::format(
          "format = \"skeltrack-capture\"\nversion = 1\nname = {}\nframe_rate = {}\n"
          "units = \"mm\"\ncalibration = \"calibration.toml\"\n"
          "centroids = \"centroids.csv\"\n"
          "# skeltrack extension: frames in the capture, also those without "
          "centroids at the end\nnum_frames = {}\n",
          TomlQuote(capture.name), TomlDouble(capture.frame_rate_hz),
          capture.NumFrames()));
}

}  // namespace skeltrack
