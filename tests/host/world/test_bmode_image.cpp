// B-mode images (world/bmode_image.hpp): dots rendered over speckle are found again at their
// positions; speckle alone, tiny blobs and images of the wrong shape give none.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "world/bmode_image.hpp"

namespace {

using sonoservo::world::BmodeDot;
using sonoservo::world::BmodeImageOptions;
using sonoservo::world::BmodeOptions;
using sonoservo::world::DotExtractOptions;

constexpr std::uint64_t kSeed = 77;

}  // namespace

TEST(BmodeImage, RenderedDotsAreExtractedWhereTheyAre) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  const BmodeOptions field;
  const std::vector<BmodeDot> dots = {{-12.3, 31.7}, {0.45, 50.2}, {11.9, 68.05}, {18.8, 40.0}};
  const sonoservo::volume::Volume img = sonoservo::world::render_bmode_image(dots, field, {}, rng);
  ASSERT_EQ(img.geometry.dims[2], 1u);
  EXPECT_EQ(img.geometry.dims[0], 191u);  // ±19 mm at 0.2 mm
  // The image's geometry maps pixel (i, j) to (x, 0, z) in the probe's frame.
  const Eigen::Matrix4d M = img.geometry.T_space_index();
  EXPECT_TRUE((M * Eigen::Vector4d(0, 0, 0, 1)).isApprox(Eigen::Vector4d(-19, 0, 0, 1)));
  EXPECT_TRUE((M * Eigen::Vector4d(95, 250, 0, 1)).isApprox(Eigen::Vector4d(0, 0, 50, 1)));
  const std::vector<BmodeDot> found = sonoservo::world::extract_bmode_dots(img, M);
  ASSERT_EQ(found.size(), dots.size());
  for (const BmodeDot& d : dots) {
    double best = 1e9;
    for (const BmodeDot& f : found) best = std::min(best, (f - d).norm());
    EXPECT_LT(best, 0.08) << d.transpose();  // the edge dot (18.8 of 19 mm) is cut, still found
  }
}

TEST(BmodeImage, SpeckleTinyBlobsAndWrongImagesGiveNoDots) {
  std::mt19937_64 rng(kSeed);
  const BmodeOptions field;
  const sonoservo::volume::Volume speckle =
      sonoservo::world::render_bmode_image({}, field, {}, rng);
  const Eigen::Matrix4d M = speckle.geometry.T_space_index();
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(speckle, M).empty());
  // One bright pixel is below min_pixels.
  sonoservo::volume::Volume one = speckle;
  reinterpret_cast<std::uint8_t*>(one.voxels.data())[5000] = 255;
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(one, M).empty());
  // A flat image (σ = 0) has nothing above its mean.
  sonoservo::volume::Volume flat = speckle;
  std::fill_n(reinterpret_cast<std::uint8_t*>(flat.voxels.data()), flat.geometry.voxel_count(),
              std::uint8_t{90});
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(flat, M).empty());
  // 3-D, 16-bit, non-finite geometry: none.
  sonoservo::volume::VolumeGeometry g3 = speckle.geometry;
  g3.dims = {10, 10, 2};
  sonoservo::volume::Volume v3;
  v3.reset(g3, sonoservo::volume::ElementType::kU8);
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(v3, M).empty());
  sonoservo::volume::Volume v16;
  v16.reset(speckle.geometry, sonoservo::volume::ElementType::kU16);
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(v16, M).empty());
  const std::vector<BmodeDot> dot = {{0.0, 40.0}};
  const sonoservo::volume::Volume img = sonoservo::world::render_bmode_image(dot, field, {}, rng);
  Eigen::Matrix4d bad = M;
  bad(0, 0) = std::nan("");
  EXPECT_TRUE(sonoservo::world::extract_bmode_dots(img, bad).empty());
  EXPECT_EQ(sonoservo::world::extract_bmode_dots(img, M).size(), 1u);
  // max_dots bounds the output.
  const std::vector<BmodeDot> many = {{-10, 20}, {-5, 30}, {0, 40}, {5, 50}, {10, 60}};
  const sonoservo::volume::Volume busy = sonoservo::world::render_bmode_image(many, field, {}, rng);
  DotExtractOptions two;
  two.max_dots = 2;
  EXPECT_EQ(sonoservo::world::extract_bmode_dots(busy, M, two).size(), 2u);
}
