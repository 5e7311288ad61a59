#include "core/io/c3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "tests/support/scratch_dir.h"

namespace skeltrack {
namespace {

namespace fs = std::filesystem;

fs::path SharedData() { return fs::path(SKELTRACK_SHARED_DATA_DIR); }

fs::path TmpDir() {
  const fs::path dir = testing_support::TestScratchDir("c3d_test");
  fs::create_directories(dir);
  return dir;
}

std::vector<fs::path> SharedC3dFiles() {
  std::vector<fs::path> out;
  if (!fs::exists(SharedData())) return out;
  for (const auto& e : fs::recursive_directory_iterator(SharedData())) {
    if (e.path().extension() == ".c3d") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

#define SKIP_WITHOUT_SHARED_DATA()                                              \
  if (!fs::exists(SharedData())) {                                              \
    GTEST_SKIP() << "shared data folder " << SharedData() << " is not present"; \
  }

// MakeTrajectories' residuals reach 3 mm: a residual step of 3/255 mm.
constexpr float kSyntheticResidualTolerance = 3.0f / 255;

// A deterministic synthetic trial: markers moving on circles, a few gaps.
MarkerTrajectories MakeTrajectories(int markers, int frames, uint32_t seed) {
  MarkerTrajectories t;
  for (int m = 0; m < markers; ++m) {
    t.labels.push_back("M" + std::to_string(m));
    t.descriptions.push_back(m % 3 == 0 ? "" : "marker " + std::to_string(m));
  }
  t.frame_rate_hz = 120.0;
  t.Resize(frames);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int f = 0; f < frames; ++f) {
    for (int m = 0; m < markers; ++m) {
      const size_t i = t.Index(f, m);
      if ((f * 7 + m * 13) % 29 == 0) continue;  // a gap
      const double a = 0.01 * f + m;
      // Multiples of 1/64 mm below 2^17 are exact floats, so the round trip
      // must be exact. (Rounding is done this way because GCC 12 folds a
      // static_cast<float> of a sin/cos pair away.)
      auto exact = [](double v) { return std::round(v * 64.0) / 64.0; };
      t.positions_mm[i] =
          Eigen::Vector3d(exact(1000 * std::cos(a)), exact(1000 * std::sin(a)),
                          exact(900 + 100 * u(rng)));
      t.valid[i] = 1;
      t.residuals[i] = 0.5f * static_cast<float>((f + m) % 7);
      t.camera_masks[i] = static_cast<uint8_t>((f + 3 * m) & 0x7f);
    }
  }
  return t;
}

// Residual tolerance: 0 for files read from disk (same residual byte and
// scale); half a residual step for synthetic trajectories whose residuals are
// quantised on writing.
void ExpectSameTrajectories(const MarkerTrajectories& a, const MarkerTrajectories& b,
                            double position_tolerance_mm, float residual_tolerance = 0) {
  ASSERT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.num_frames, b.num_frames);
  EXPECT_FLOAT_EQ(static_cast<float>(a.frame_rate_hz),
                  static_cast<float>(b.frame_rate_hz));
  ASSERT_EQ(a.valid, b.valid);
  size_t mismatches = 0;
  size_t first_mismatch = a.positions_mm.size();
  for (size_t i = 0; i < a.positions_mm.size(); ++i) {
    if (!a.valid[i]) continue;
    if (position_tolerance_mm == 0.0) {
      if (a.positions_mm[i] != b.positions_mm[i]) ++mismatches;
    } else if ((a.positions_mm[i] - b.positions_mm[i]).cwiseAbs().maxCoeff() >
               position_tolerance_mm) {
      ++mismatches;
    }
    if (std::fabs(a.residuals[i] - b.residuals[i]) > residual_tolerance) ++mismatches;
    if (a.camera_masks[i] != b.camera_masks[i]) ++mismatches;
    if (mismatches > 0 && first_mismatch == a.positions_mm.size()) first_mismatch = i;
  }
  if (mismatches > 0) {
    const size_t i = first_mismatch;
    ADD_FAILURE() << mismatches << " mismatches; first at sample " << i << ": position "
                  << a.positions_mm[i].transpose() << " vs "
                  << b.positions_mm[i].transpose() << ", residual " << a.residuals[i]
                  << " vs " << b.residuals[i] << ", mask " << int{a.camera_masks[i]}
                  << " vs " << int{b.camera_masks[i]};
  }
}

TEST(C3dTest, DecFloatConversion) {
  const uint8_t one[4] = {0x80, 0x40, 0x00, 0x00};  // VAX F-float 1.0
  EXPECT_EQ(DecToFloat(one), 1.0f);
  const uint8_t minus_half[4] = {0x00, 0xc0, 0x00, 0x00};  // -0.5
  EXPECT_EQ(DecToFloat(minus_half), -0.5f);
  const uint8_t zero[4] = {0x00, 0x00, 0x12, 0x34};  // zero exponent reads as 0
  EXPECT_EQ(DecToFloat(zero), 0.0f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1e6f, 1e6f);
  for (int i = 0; i < 1000; ++i) {
    const float v = u(rng);
    uint8_t b[4];
    FloatToDec(v, b);
    EXPECT_EQ(DecToFloat(b), v);
  }
}

TEST(C3dTest, EverySharedFileLoadsOrFailsCleanly) {
  SKIP_WITHOUT_SHARED_DATA();
  const std::vector<fs::path> files = SharedC3dFiles();
  ASSERT_GE(files.size(), 29u);
  int loaded = 0;
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.string());
    try {
      const C3dFile c3d = ReadC3dFile(path);
      const MarkerTrajectories& t = c3d.trajectories;
      EXPECT_GT(t.NumMarkers(), 0);
      EXPECT_GT(t.num_frames, 0);
      EXPECT_GT(t.frame_rate_hz, 0.0);
      EXPECT_EQ(t.positions_mm.size(),
                static_cast<size_t>(t.num_frames) * t.NumMarkers());
      size_t valid = 0;
      for (uint8_t v : t.valid) valid += v;
      EXPECT_GT(valid, 0u);
      // Positions are in mm: a lab is at most tens of metres across.
      for (size_t i = 0; i < t.positions_mm.size(); ++i) {
        if (t.valid[i]) {
          ASSERT_LT(t.positions_mm[i].norm(), 5e4);
        }
      }
      ++loaded;
    } catch (const InputError& e) {
      // A clean refusal names the file.
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    }
  }
  // Today every shared file loads; a regression would show here.
  EXPECT_EQ(loaded, static_cast<int>(files.size()));
}

TEST(C3dTest, KnownFilesHaveTheirDocumentedContent) {
  SKIP_WITHOUT_SHARED_DATA();
  {
    const C3dFile c3d = ReadC3dFile(SharedData() / "mocaprecovery_numediart/135_02.c3d");
    EXPECT_EQ(c3d.trajectories.NumMarkers(), 41);
    EXPECT_EQ(c3d.trajectories.num_frames, 5202);
    EXPECT_DOUBLE_EQ(c3d.trajectories.frame_rate_hz, 120.0);
    EXPECT_GE(c3d.trajectories.Find("LFHD"), 0);  // "male:LFHD" without the prefix
    EXPECT_EQ(c3d.processor, C3dProcessor::kIntel);
  }
  {
    // POINT:LABELS has no description byte; DESCRIPTIONS has zero length.
    const C3dFile c3d =
        ReadC3dFile(SharedData() / "btkdata/C3DSamples/others/mocap36.c3d");
    EXPECT_EQ(c3d.trajectories.NumMarkers(), 36);
    EXPECT_EQ(c3d.trajectories.num_frames, 1380);
    EXPECT_EQ(c3d.trajectories.labels[0], "Skeleton_Hip2");
    EXPECT_EQ(c3d.trajectories.labels[1], "Skeleton_Hip1");
    for (const std::string& d : c3d.trajectories.descriptions) EXPECT_EQ(d, "");
  }
  {
    // PhoeniX: POINT:DATA_START = 0 and POINT:FRAMES one more than stored.
    const C3dFile c3d =
        ReadC3dFile(SharedData() / "btkdata/C3DSamples/c3d.org/sample13/Dance.c3d");
    EXPECT_EQ(c3d.trajectories.NumMarkers(), 40);
    EXPECT_EQ(c3d.trajectories.num_frames, 499);
    EXPECT_NEAR(c3d.trajectories.frame_rate_hz, 65.05, 0.01);
    bool data_start_warning = false;
    for (const std::string& w : c3d.warnings) {
      data_start_warning |= w.find("DATA_START is 0") != std::string::npos;
    }
    EXPECT_TRUE(data_start_warning);
  }
  {
    // Units m: converted to mm once, at load.
    const C3dFile c3d =
        ReadC3dFile(SharedData() / "kineticstoolkit/data/kinematics_tennis_serve.c3d");
    EXPECT_EQ(c3d.units, "m");
    EXPECT_EQ(c3d.trajectories.num_frames, 1092);
    const int c7 = c3d.trajectories.Find("C7");
    ASSERT_GE(c7, 0);
    double max_abs = 0.0;
    for (int f = 0; f < c3d.trajectories.num_frames; ++f) {
      if (c3d.trajectories.Valid(f, c7)) {
        max_abs =
            std::max(max_abs, c3d.trajectories.Position(f, c7).cwiseAbs().maxCoeff());
      }
    }
    EXPECT_GT(max_abs, 1000.0);  // C7 is more than a metre from the origin (mm)
    EXPECT_LT(max_abs, 10000.0);
  }
  {
    // DEC float data with an analog block.
    const C3dFile c3d =
        ReadC3dFile(SharedData() / "btkdata/C3DSamples/others/FunctionalLHip.c3d");
    EXPECT_EQ(c3d.processor, C3dProcessor::kDec);
    EXPECT_EQ(c3d.trajectories.num_frames, 1577);
    EXPECT_DOUBLE_EQ(c3d.trajectories.frame_rate_hz, 120.0);
  }
}

// The c3d.org sample01 set: one trial in Intel, DEC and MIPS, integer and float.
TEST(C3dTest, ProcessorsAndFormatsAgree) {
  SKIP_WITHOUT_SHARED_DATA();
  const fs::path dir = SharedData() / "btkdata/C3DSamples/c3d.org/sample01";
  const C3dFile pr = ReadC3dFile(dir / "Eb015pr.c3d");
  const C3dFile sr = ReadC3dFile(dir / "Eb015sr.c3d");
  const C3dFile vr = ReadC3dFile(dir / "Eb015vr.c3d");
  const C3dFile pi = ReadC3dFile(dir / "Eb015pi.c3d");
  const C3dFile si = ReadC3dFile(dir / "Eb015si.c3d");
  const C3dFile vi = ReadC3dFile(dir / "Eb015vi.c3d");
  EXPECT_EQ(pr.processor, C3dProcessor::kIntel);
  EXPECT_EQ(sr.processor, C3dProcessor::kMips);
  EXPECT_EQ(vr.processor, C3dProcessor::kDec);
  EXPECT_FALSE(pr.integer_data);
  EXPECT_TRUE(pi.integer_data);
  EXPECT_EQ(pr.trajectories.NumMarkers(), 26);
  EXPECT_EQ(pr.trajectories.num_frames, 450);
  // Same numbers, whatever the byte order or float format.
  ExpectSameTrajectories(pr.trajectories, sr.trajectories, 0.0);
  ExpectSameTrajectories(pr.trajectories, vr.trajectories, 0.0);
  ExpectSameTrajectories(pi.trajectories, si.trajectories, 0.0);
  ExpectSameTrajectories(pi.trajectories, vi.trajectories, 0.0);
  EXPECT_EQ(pr.analog, sr.analog);
  EXPECT_EQ(pr.analog, vr.analog);
  EXPECT_EQ(pi.analog, si.analog);
  EXPECT_EQ(pi.analog, vi.analog);
  ASSERT_EQ(pr.analog.size(), 450u * 64u);
  // Integer vs float: the same trial, within the integer quantum (scale).
  const C3dParameter* scale = pi.FindParameter("POINT", "SCALE");
  ASSERT_NE(scale, nullptr);
  ASSERT_GT(scale->Number(0), 0.0);
  ASSERT_EQ(pi.trajectories.valid, pr.trajectories.valid);
  double worst = 0.0;
  for (size_t i = 0; i < pi.trajectories.positions_mm.size(); ++i) {
    if (!pi.trajectories.valid[i]) continue;
    worst = std::max(worst,
                     (pi.trajectories.positions_mm[i] - pr.trajectories.positions_mm[i])
                         .cwiseAbs()
                         .maxCoeff());
  }
  EXPECT_LE(worst, scale->Number(0));
}

TEST(C3dTest, RoundTripOfRealFilesIsExact) {
  SKIP_WITHOUT_SHARED_DATA();
  for (const char* name :
       {"mocaprecovery_numediart/135_02.c3d", "ezc3d_testfiles/Qualisys.c3d",
        "opensim_core/OpenSim/Tests/shared/walking2.c3d",
        "btkdata/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d"}) {
    SCOPED_TRACE(name);
    const C3dFile original = ReadC3dFile(SharedData() / name);
    const fs::path out = TmpDir() / (fs::path(name).stem().string() + "_rt.c3d");
    WriteC3dFile(out, original);
    const C3dFile back = ReadC3dFile(out);
    ExpectSameTrajectories(original.trajectories, back.trajectories, 0.0);
    EXPECT_EQ(original.trajectories.descriptions, back.trajectories.descriptions);
    EXPECT_EQ(back.processor, C3dProcessor::kIntel);
    EXPECT_FALSE(back.integer_data);
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
    // Analog samples survive.
    EXPECT_EQ(original.analog_values_per_frame, back.analog_values_per_frame);
    EXPECT_EQ(original.analog, back.analog);
    // Every group of the original (vendor ones included) is kept, with its
    // parameters.
    for (const C3dGroup& g : original.groups) {
      const C3dGroup* h = back.FindGroup(g.name);
      ASSERT_NE(h, nullptr) << g.name;
      for (const C3dParameter& p : g.parameters) {
        const C3dParameter* q = h->Find(p.name);
        ASSERT_NE(q, nullptr) << g.name << ":" << p.name;
        if (g.name == "POINT" || g.name == "ANALOG" || g.name == "TRIAL") continue;
        EXPECT_EQ(p.data, q->data) << g.name << ":" << p.name;
        EXPECT_EQ(p.dimensions, q->dimensions) << g.name << ":" << p.name;
      }
    }
  }
}

TEST(C3dTest, RoundTripOfIntegerDecAndMetreFilesWithinFloatPrecision) {
  SKIP_WITHOUT_SHARED_DATA();
  for (const char* name : {"btkdata/C3DSamples/c3d.org/sample01/Eb015vi.c3d",
                           "btkdata/C3DSamples/c3d.org/sample01/Eb015si.c3d",
                           "kineticstoolkit/data/kinematics_tennis_serve_2players.c3d"}) {
    SCOPED_TRACE(name);
    const C3dFile original = ReadC3dFile(SharedData() / name);
    const C3dFile back = ParseC3d(SerializeC3d(original), "memory");
    // float holds ~7 digits: 1e-3 mm at metre scale.
    ExpectSameTrajectories(original.trajectories, back.trajectories, 2e-3);
    EXPECT_EQ(back.units, "mm");
  }
}

TEST(C3dTest, SyntheticRoundTripWithMoreThan255Labels) {
  const MarkerTrajectories t = MakeTrajectories(300, 20, 1);
  const fs::path out = TmpDir() / "many_labels.c3d";
  WriteC3d(out, t);
  const C3dFile back = ReadC3dFile(out);
  ExpectSameTrajectories(t, back.trajectories, 0.0, kSyntheticResidualTolerance);
  EXPECT_EQ(back.trajectories.descriptions, t.descriptions);
  const C3dParameter* labels = back.FindParameter("POINT", "LABELS");
  const C3dParameter* labels2 = back.FindParameter("POINT", "LABELS2");
  ASSERT_NE(labels, nullptr);
  ASSERT_NE(labels2, nullptr);
  EXPECT_EQ(labels->Strings().size(), 255u);
  EXPECT_EQ(labels2->Strings().size(), 45u);
  EXPECT_NE(back.FindParameter("POINT", "DESCRIPTIONS2"), nullptr);
}

TEST(C3dTest, SyntheticRoundTripWithMoreThan65535Frames) {
  const MarkerTrajectories t = MakeTrajectories(2, 70000, 2);
  const C3dFile back = ParseC3d(SerializeC3d(C3dFileFromTrajectories(t)), "memory");
  ExpectSameTrajectories(t, back.trajectories, 0.0, kSyntheticResidualTolerance);
  EXPECT_EQ(back.trajectories.num_frames, 70000);
  const C3dParameter* end = back.FindParameter("TRIAL", "ACTUAL_END_FIELD");
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->Number(0), 70000 - 65536);  // low word
  EXPECT_EQ(end->Number(1), 1);              // high word
  const C3dParameter* frames = back.FindParameter("POINT", "FRAMES");
  ASSERT_NE(frames, nullptr);
  EXPECT_EQ(frames->type, C3dType::kFloat);
  EXPECT_EQ(frames->Number(0), 70000.0);
}

TEST(C3dTest, InvalidPointsResidualsAndMasks) {
  MarkerTrajectories t = MakeTrajectories(3, 4, 3);
  t.valid[t.Index(1, 1)] = 0;
  t.camera_masks[t.Index(2, 0)] = 0x55;
  t.residuals[t.Index(2, 0)] = 1.5f;
  const C3dFile back = ParseC3d(SerializeC3d(C3dFileFromTrajectories(t)), "memory");
  EXPECT_FALSE(back.trajectories.Valid(1, 1));
  EXPECT_EQ(back.trajectories.residuals[t.Index(1, 1)], -1.0f);
  EXPECT_EQ(back.trajectories.camera_masks[t.Index(2, 0)], 0x55);
  EXPECT_EQ(back.trajectories.residuals[t.Index(2, 0)], 1.5f);
  // The residual step is max residual / 255: 3.0 / 255 here. Residuals that are
  // multiples of 0.5 come back to within half a step.
  for (size_t i = 0; i < t.residuals.size(); ++i) {
    if (t.valid[i]) {
      EXPECT_NEAR(back.trajectories.residuals[i], t.residuals[i], 3.0 / 510);
    }
  }
}

// The positions of a point at exactly (0, 0, 0) with residual 0 are the
// "all-zero" convention for a missing point of old writers.
TEST(C3dTest, AllZeroPointsAreInvalid) {
  MarkerTrajectories t = MakeTrajectories(2, 3, 4);
  t.positions_mm[t.Index(0, 0)] = Eigen::Vector3d::Zero();
  t.valid[t.Index(0, 0)] = 1;
  t.residuals[t.Index(0, 0)] = 0.0f;
  const C3dFile back = ParseC3d(SerializeC3d(C3dFileFromTrajectories(t)), "memory");
  EXPECT_FALSE(back.trajectories.Valid(0, 0));
}

// An independent reading of the bytes the writer produced, field by field as
// the C3D User Guide lays them out (no code shared with the reader): stands in
// for a third-party reader, none being installable here.
TEST(C3dTest, WrittenBytesFollowTheSpecification) {
  const MarkerTrajectories t = MakeTrajectories(5, 10, 5);
  const std::string bytes = SerializeC3d(C3dFileFromTrajectories(t));
  auto u8 = [&](size_t i) { return static_cast<uint8_t>(bytes.at(i)); };
  auto u16 = [&](size_t i) { return static_cast<uint16_t>(u8(i) | (u8(i + 1) << 8)); };
  auto f32 = [&](size_t i) {
    uint32_t b = u8(i) | (u8(i + 1) << 8) | (u8(i + 2) << 16) |
                 (static_cast<uint32_t>(u8(i + 3)) << 24);
    float f;
    std::memcpy(&f, &b, 4);
    return f;
  };
  ASSERT_EQ(bytes.size() % 512, 0u);
  EXPECT_EQ(u8(1), 0x50);  // key
  const size_t param_start = (u8(0) - 1) * 512;
  EXPECT_EQ(param_start, 512u);
  EXPECT_EQ(u16(2), 5);                // points
  EXPECT_EQ(u16(4), 0);                // analog values per frame
  EXPECT_EQ(u16(6), 1);                // first frame
  EXPECT_EQ(u16(8), 10);               // last frame
  EXPECT_LT(f32(12), 0.0f);            // float data
  EXPECT_FLOAT_EQ(f32(20), 120.0f);    // rate
  EXPECT_EQ(u8(param_start + 3), 84);  // Intel
  const size_t data_start = (u16(16) - 1) * 512;
  EXPECT_EQ(u16(16), 2 + u8(param_start + 2));
  // Walk the parameter records.
  std::map<int, std::string> group_names;
  std::map<std::string, std::pair<size_t, std::vector<int>>> params;  // data offset, dims
  size_t pos = param_start + 4;
  for (;;) {
    const int nchars = static_cast<int8_t>(u8(pos));
    const int id = static_cast<int8_t>(u8(pos + 1));
    if (nchars == 0) break;
    const std::string name = bytes.substr(pos + 2, std::abs(nchars));
    const size_t off_at = pos + 2 + std::abs(nchars);
    const uint16_t next = u16(off_at);
    if (id < 0) {
      group_names[-id] = name;
    } else {
      const size_t nd = u8(off_at + 3);
      std::vector<int> dims;
      for (size_t i = 0; i < nd; ++i) dims.push_back(u8(off_at + 4 + i));
      params[group_names[id] + ":" + name] = {off_at + 4 + nd, dims};
    }
    if (next == 0) break;
    pos = off_at + next;
  }
  ASSERT_TRUE(params.count("POINT:LABELS"));
  ASSERT_TRUE(params.count("POINT:USED"));
  ASSERT_TRUE(params.count("POINT:RATE"));
  ASSERT_TRUE(params.count("POINT:UNITS"));
  ASSERT_TRUE(params.count("POINT:DATA_START"));
  EXPECT_EQ(u16(params["POINT:USED"].first), 5);
  EXPECT_EQ(u16(params["POINT:DATA_START"].first), u16(16));
  EXPECT_FLOAT_EQ(f32(params["POINT:RATE"].first), 120.0f);
  EXPECT_EQ(bytes.substr(params["POINT:UNITS"].first, 2), "mm");
  const auto& [labels_at, dims] = params["POINT:LABELS"];
  ASSERT_EQ(dims.size(), 2u);
  EXPECT_EQ(dims[1], 5);
  for (int m = 0; m < 5; ++m) {
    std::string label = bytes.substr(labels_at + m * dims[0], dims[0]);
    label.erase(label.find_last_not_of(' ') + 1);
    EXPECT_EQ(label, t.labels[m]);
  }
  // Frame f, marker m: 4 floats at data_start + (f * 5 + m) * 16.
  for (int f = 0; f < 10; ++f) {
    for (int m = 0; m < 5; ++m) {
      const size_t at = data_start + (f * 5 + m) * 16;
      if (!t.Valid(f, m)) {
        EXPECT_LT(f32(at + 12), 0.0f);
        continue;
      }
      EXPECT_EQ(f32(at), static_cast<float>(t.Position(f, m).x()));
      EXPECT_EQ(f32(at + 4), static_cast<float>(t.Position(f, m).y()));
      EXPECT_EQ(f32(at + 8), static_cast<float>(t.Position(f, m).z()));
      const int word = static_cast<int>(f32(at + 12));
      EXPECT_EQ((word >> 8) & 0x7f, t.camera_masks[t.Index(f, m)]);
    }
  }
}

// Patches the POINT:UNITS characters of a serialised file.
std::string WithUnits(std::string bytes, const std::string& units) {
  const size_t at = bytes.find("UNITS");
  EXPECT_NE(at, std::string::npos);
  // name, offset word (2), type, ndims, one dimension byte, then the chars.
  bytes.replace(at + 5 + 2 + 1 + 1 + 1, 2, units);
  return bytes;
}

TEST(C3dTest, CentimetreUnitsAreConvertedToMm) {
  const MarkerTrajectories t = MakeTrajectories(2, 5, 6);
  const C3dFile back =
      ParseC3d(WithUnits(SerializeC3d(C3dFileFromTrajectories(t)), "cm"), "memory");
  EXPECT_EQ(back.units, "cm");
  for (size_t i = 0; i < t.positions_mm.size(); ++i) {
    if (t.valid[i]) {
      EXPECT_NEAR((back.trajectories.positions_mm[i] - 10 * t.positions_mm[i]).norm(),
                  0.0, 1e-6);
    }
  }
  EXPECT_THROW(
      ParseC3d(WithUnits(SerializeC3d(C3dFileFromTrajectories(t)), "ft"), "memory"),
      InputError);
}

TEST(C3dTest, DataStartZeroUsesTheHeader) {
  const MarkerTrajectories t = MakeTrajectories(2, 5, 8);
  std::string bytes = SerializeC3d(C3dFileFromTrajectories(t));
  const size_t at = bytes.find("DATA_START");
  ASSERT_NE(at, std::string::npos);
  // name, offset word, type, ndims (0: scalar), then the int16.
  bytes[at + 10 + 2 + 2] = 0;
  bytes[at + 10 + 2 + 3] = 0;
  const C3dFile back = ParseC3d(bytes, "memory");
  ExpectSameTrajectories(t, back.trajectories, 0.0, kSyntheticResidualTolerance);
  ASSERT_FALSE(back.warnings.empty());
  EXPECT_NE(back.warnings[0].find("DATA_START is 0"), std::string::npos);
}

TEST(C3dTest, BadInputThrowsInputErrorNamingFileAndOffset) {
  const MarkerTrajectories t = MakeTrajectories(3, 50, 9);
  const std::string good = SerializeC3d(C3dFileFromTrajectories(t));
  auto message = [](const std::string& bytes) -> std::string {
    try {
      ParseC3d(bytes, "trial.c3d");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // Truncated in the data.
  std::string m = message(good.substr(0, good.size() - 2000));
  EXPECT_NE(m.find("trial.c3d"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  EXPECT_NE(m.find("byte "), std::string::npos) << m;
  // Shorter than a header.
  EXPECT_NE(message(good.substr(0, 100)).find("header"), std::string::npos);
  // Not a C3D file.
  std::string wrong = good;
  wrong[1] = 0x42;
  EXPECT_NE(message(wrong).find("not a C3D file"), std::string::npos);
  // Unknown processor.
  std::string cpu = good;
  cpu[512 + 3] = 99;
  EXPECT_NE(message(cpu).find("processor"), std::string::npos);
  // Parameter block pointing past the end.
  std::string far = good;
  far[0] = static_cast<char>(200);
  EXPECT_NE(message(far).find("trial.c3d"), std::string::npos);
  // Missing file.
  EXPECT_THROW(ReadC3dFile(TmpDir() / "does_not_exist.c3d"), InputError);
}

// Mutated and truncated versions of real and synthetic files either load or
// throw InputError; nothing else (the fuzz target does this at scale).
TEST(C3dTest, MutatedFilesNeverCrash) {
  std::vector<std::string> seeds = {
      SerializeC3d(C3dFileFromTrajectories(MakeTrajectories(4, 30, 10)))};
  if (fs::exists(SharedData())) {
    seeds.push_back(
        ReadFileToString(SharedData() / "btkdata/C3DSamples/others/mocap36.c3d"));
    seeds.push_back(ReadFileToString(SharedData() /
                                     "btkdata/C3DSamples/c3d.org/sample01/Eb015vi.c3d"));
  }
  std::mt19937 rng(11);
  int ok = 0;
  int refused = 0;
  for (const std::string& seed : seeds) {
    for (int trial = 0; trial < 150; ++trial) {
      std::string bytes = seed;
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < flips; ++i) {
        // Mostly the header and parameters, where the structure lives.
        const size_t limit = std::min<size_t>(bytes.size(), 4096);
        bytes[rng() % limit] = static_cast<char>(rng());
      }
      if (trial % 5 == 0) bytes.resize(rng() % bytes.size());
      try {
        ParseC3d(bytes, "mutated.c3d");
        ++ok;
      } catch (const InputError&) {
        ++refused;
      }
    }
  }
  EXPECT_EQ(ok + refused, 150 * static_cast<int>(seeds.size()));
  EXPECT_GT(ok, 0);
  EXPECT_GT(refused, 0);
}

TEST(C3dTest, ParameterHelpers) {
  const C3dParameter s = C3dParameter::FromStrings("LABELS", {"A", "LONGER", ""});
  EXPECT_EQ(s.dimensions, (std::vector<int>{6, 3}));
  EXPECT_EQ(s.Strings(), (std::vector<std::string>{"A", "LONGER", ""}));
  const C3dParameter i = C3dParameter::FromInt16s("X", {-3, 7}, false);
  EXPECT_EQ(i.Numbers(), (std::vector<double>{-3, 7}));
  const C3dParameter f = C3dParameter::FromFloats("Y", {2.5f}, true);
  EXPECT_TRUE(f.dimensions.empty());
  EXPECT_EQ(f.NumElements(), 1u);
  EXPECT_EQ(f.Number(0), 2.5);
  C3dGroup g;
  g.Set(i);
  g.Set(C3dParameter::FromInt16s("x", {1}, true));  // same name, case-insensitive
  ASSERT_EQ(g.parameters.size(), 1u);
  EXPECT_EQ(g.Find("X")->Number(0), 1);
  g.Remove("X");
  EXPECT_EQ(g.Find("X"), nullptr);
}

}  // namespace
}  // namespace skeltrack
