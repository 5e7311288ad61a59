#include "core/reconstruction/static_reflections.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace skeltrack {
namespace {

// One camera's frame of centroids (pixels and their index; the mask reads
// nothing else).
FrameObservations OneCamera(int frame, std::vector<Eigen::Vector2d> pixels) {
  FrameObservations obs;
  obs.frame = frame;
  obs.pixels = {std::move(pixels)};
  obs.normalized = obs.pixels;
  obs.pixel_index = {PointIndex2d(obs.pixels[0])};
  return obs;
}

// The 2-D links of `current` into `previous`: the nearest centroid within
// 4 px (what 2-D tracking gives a centroid that stays put or creeps).
std::vector<std::vector<int>> Links(const FrameObservations& current,
                                    const FrameObservations& previous) {
  std::vector<int> links(current.pixels[0].size(), -1);
  if (previous.pixel_index.empty()) return {links};
  for (size_t i = 0; i < links.size(); ++i) {
    links[i] = previous.pixel_index[0].Nearest(current.pixels[0][i], 4.0,
                                               [](int) { return true; });
  }
  return {links};
}

// A fixed spot with centroid noise of about 0.3 px (deterministic).
Eigen::Vector2d Fixed(int frame) {
  return {500.0 + 0.3 * std::sin(1.7 * frame), 400.0 + 0.3 * std::cos(2.3 * frame)};
}

// Runs `frames` frames of a fixed centroid (index 0, absent where `present`
// says so), one moving 3 px a frame and one creeping 0.5 px a frame; calls
// check(frame, mask) after each update.
template <typename Present, typename Check>
void RunFrames(StaticReflections* mask, int frames, Present present, Check check) {
  FrameObservations previous;
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Vector2d> pixels;
    if (present(f)) pixels.push_back(Fixed(f));
    pixels.push_back({100.0 + 3.0 * f, 200.0});
    pixels.push_back({800.0 + 0.5 * f, 700.0});
    FrameObservations current = OneCamera(f, std::move(pixels));
    mask->Update(current, Links(current, previous));
    check(f, *mask, present(f));
    previous = std::move(current);
  }
}

TEST(StaticReflectionsTest, ASpotNoLabelExplainsBecomesAReflection) {
  StaticReflectionOptions options;
  StaticReflections mask(options);
  RunFrames(
      &mask, 120, [](int) { return true; },
      [&](int f, const StaticReflections& m, bool) {
        // The fixed centroid sat on its spot in f + 1 frames.
        EXPECT_EQ(m.IsReflection(0, 0), f + 1 >= options.min_frames) << "frame " << f;
        EXPECT_FALSE(m.IsReflection(0, 1)) << "frame " << f;
        EXPECT_FALSE(m.IsReflection(0, 2)) << "frame " << f;
      });
  ASSERT_EQ(mask.ReflectionImages().size(), 1u);
  EXPECT_EQ(mask.ReflectionImages()[0], (CentroidRef{0, 0}));
  EXPECT_FALSE(mask.IsReflection(0, 3));
  EXPECT_FALSE(mask.IsReflection(1, 0));
}

TEST(StaticReflectionsTest, AStillMarkerItsLabelExplainsIsNoReflection) {
  StaticReflections mask{StaticReflectionOptions{}};
  FrameObservations previous;
  for (int f = 0; f < 200; ++f) {
    FrameObservations current = OneCamera(f, {Fixed(f)});
    mask.Update(current, Links(current, previous));
    EXPECT_FALSE(mask.IsReflection(0, 0)) << "frame " << f;
    EXPECT_FALSE(mask.SettledReflection(0, 0)) << "frame " << f;
    // Its label explains it in half the frames (a marker standing, seen by
    // few cameras, its label lost now and then).
    mask.RecordExplanation(0, 0, f % 2 == 0);
    previous = std::move(current);
  }
  EXPECT_TRUE(mask.ReflectionImages().empty());
}

TEST(StaticReflectionsTest, ALabelledMarkerStandingStillStartsNoSpot) {
  StaticReflections mask{StaticReflectionOptions{}};
  FrameObservations previous;
  std::vector<int> images;
  for (int f = 0; f < 100; ++f) {
    FrameObservations current = OneCamera(f, {Fixed(f)});
    mask.Update(current, Links(current, previous));
    EXPECT_FALSE(mask.IsReflection(0, 0)) << "frame " << f;
    mask.SpotImages(0, 1, &images);
    EXPECT_TRUE(images.empty()) << "frame " << f;
    mask.MarkLabelled(0, 0);  // its label's point took it
    previous = std::move(current);
  }
}

TEST(StaticReflectionsTest, AReflectionALabelTookNowAndThenStaysOne) {
  StaticReflections mask{StaticReflectionOptions{}};
  FrameObservations previous;
  for (int f = 0; f < 400; ++f) {
    FrameObservations current = OneCamera(f, {Fixed(f)});
    mask.Update(current, Links(current, previous));
    if (f >= 100) {
      EXPECT_TRUE(mask.IsReflection(0, 0)) << "frame " << f;
    }
    // Hundreds of frames explained so rarely settle its verdict.
    EXPECT_EQ(mask.SettledReflection(0, 0), f >= 299) << "frame " << f;
    // A label passing over it explains it in one frame of ten.
    mask.RecordExplanation(0, 0, f % 10 == 0);
    previous = std::move(current);
  }
}

TEST(StaticReflectionsTest, AFlickeringReflectionStaysLearnedALongAbsenceForgetsIt) {
  StaticReflectionOptions options;
  StaticReflections mask(options);
  const int gone_from = 150, back_at = gone_from + options.forget_after_frames + 1;
  auto present = [&](int f) {
    if (f >= gone_from && f < back_at) return false;  // the body hides it
    return f % 7 != 3;                                // and it flickers off
  };
  RunFrames(&mask, 300, present, [&](int f, const StaticReflections& m, bool here) {
    if (!here) return;
    if (f >= 80 && f < gone_from) {
      EXPECT_TRUE(m.IsReflection(0, 0)) << "frame " << f;
    }
    // Learned again from its return.
    if (f >= back_at && f < back_at + options.min_frames) {
      EXPECT_FALSE(m.IsReflection(0, 0)) << "frame " << f;
    }
    if (f >= back_at + 80) {
      EXPECT_TRUE(m.IsReflection(0, 0)) << "frame " << f;
    }
  });
}

TEST(StaticReflectionsTest, SwitchedOffItHoldsNothing) {
  StaticReflectionOptions options;
  options.enabled = false;
  StaticReflections mask(options);
  RunFrames(
      &mask, 100, [](int) { return true; },
      [](int f, const StaticReflections& m, bool) {
        EXPECT_FALSE(m.IsReflection(0, 0)) << "frame " << f;
      });
  EXPECT_TRUE(mask.ReflectionImages().empty());
}

}  // namespace
}  // namespace skeltrack
