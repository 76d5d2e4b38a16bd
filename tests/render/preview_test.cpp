// The preview camera: pixel directions, depth of a plane facing the camera (z_C = distance everywhere),
// normals and ids, framing, and the EXR / PNG files read back.
#include "render/preview.h"

#include <gtest/gtest.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>

#include "render/image_io.h"
#include "sim/error.h"
#include "test_utils/analytic_meshes.h"

namespace seatwin::render {
namespace {

// a camera at the origin looking straight down (+z of W) with x_C = east, y_C = south
PreviewCamera DownCamera(int w, int h) {
  PreviewCamera c;
  c.width_px = w;
  c.height_px = h;
  c.hfov_deg = 60.0;
  c.X_WC.linear() << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // columns x_C = (0,1,0), y_C = (−1,0,0), z_C = (0,0,1)
  return c;
}

TEST(PreviewTest, PixelDirectionsFollowThePinholeEquation) {
  const PreviewCamera c = DownCamera(100, 50);
  const Eigen::Vector3d centre = PixelDirection_C(c, 49.5, 24.5);
  EXPECT_NEAR((centre - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  // the left edge of pixel 0 is at −hfov/2
  const Eigen::Vector3d edge = PixelDirection_C(c, -0.5, 24.5);
  EXPECT_NEAR(std::atan2(-edge.x(), edge.z()) * 180.0 / M_PI, 30.0, 1e-9);
}

TEST(PreviewTest, PlaneFacingTheCameraHasConstantDepth) {
  auto rs = RayScene::Build(test::SceneOf({test::MakeTestPlane(12.0, 100.0, 4)}));
  const PreviewImage img = RenderPreview(*rs, DownCamera(64, 48));
  ASSERT_EQ(img.depth_m.size(), 64u * 48u);
  for (std::size_t i = 0; i < img.depth_m.size(); ++i) {
    EXPECT_NEAR(img.depth_m[i], 12.0f, 1e-4f);
    EXPECT_EQ(img.object_id[i], 0);
    EXPECT_NEAR(img.normal_W[i].z(), -1.0f, 1e-6f);
  }
}

TEST(PreviewTest, MissesAreInfiniteAndMinusOne) {
  auto rs = RayScene::Build(test::SceneOf({test::MakeTestSphere({0, 0, 10}, 1.0, 32)}));
  const PreviewImage img = RenderPreview(*rs, DownCamera(40, 40));
  EXPECT_EQ(img.object_id[0], -1);
  EXPECT_TRUE(std::isinf(img.depth_m[0]));
  EXPECT_EQ(img.object_id[20 * 40 + 20], 0);
  EXPECT_NEAR(img.depth_m[20 * 40 + 20], 9.0f, 0.02f);
}

TEST(PreviewTest, FramingCameraSeesTheWholeScene) {
  const scenes::Scene s = test::SceneOf({test::MakeTestSphere({50, -20, 30}, 3.0, 32)});
  const PreviewCamera c = FramingCamera(s, 80, 60);
  // looking at the centre, image rows going down in W
  EXPECT_GT(c.X_WC.linear().col(2).dot((Eigen::Vector3d(50, -20, 30) - c.X_WC.translation()).normalized()), 0.9999);
  EXPECT_GE(c.X_WC.linear().col(1).z(), 0.0);
  EXPECT_NEAR(c.X_WC.linear().determinant(), 1.0, 1e-12);
  auto rs = RayScene::Build(s);
  const PreviewImage img = RenderPreview(*rs, c);
  int hits = 0;
  for (int id : img.object_id) hits += id == 0 ? 1 : 0;
  EXPECT_GT(hits, 80 * 60 / 10);
  // nothing hit on the border rows: the sphere fits
  for (int u = 0; u < 80; ++u) EXPECT_EQ(img.object_id[u], -1);
}

TEST(PreviewTest, ExrAndPngRoundTrip) {
  auto rs = RayScene::Build(test::SceneOf({test::MakeTestPlane(7.5, 100.0, 2)}));
  const PreviewImage img = RenderPreview(*rs, DownCamera(32, 16));
  const auto dir = std::filesystem::temp_directory_path() / ("seatwin_preview_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string exr = (dir / "p.exr").string(), png = (dir / "p.png").string();
  WritePreviewExr(exr, img);
  WritePreviewRgb(png, img);
  // EXR: the Z and id channels
  Imf::InputFile in(exr.c_str());
  const auto dw = in.header().dataWindow();
  ASSERT_EQ(dw.max.x - dw.min.x + 1, 32);
  ASSERT_EQ(dw.max.y - dw.min.y + 1, 16);
  ASSERT_NE(in.header().channels().findChannel("N.Z"), nullptr);
  std::vector<float> z(32 * 16), id(32 * 16);
  Imf::FrameBuffer fb;
  fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float), 32 * sizeof(float)));
  fb.insert("id", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(id.data()), sizeof(float), 32 * sizeof(float)));
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  for (std::size_t i = 0; i < z.size(); ++i) {
    EXPECT_NEAR(z[i], 7.5f, 1e-4f);
    EXPECT_EQ(id[i], 0.0f);
  }
  // PNG: 32×16, 3 channels, the same bytes
  auto png_in = OIIO::ImageInput::open(png);
  ASSERT_TRUE(png_in);
  EXPECT_EQ(png_in->spec().width, 32);
  EXPECT_EQ(png_in->spec().nchannels, 3);
  std::vector<unsigned char> rgb(32 * 16 * 3);
  ASSERT_TRUE(png_in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, rgb.data()));
  EXPECT_EQ(rgb, img.rgb);
  // an unwritable path is an input error naming it
  EXPECT_THROW(WritePreviewRgb((dir / "no_such_dir" / "x.png").string(), img), sim::InputError);
  EXPECT_THROW(WritePreviewExr((dir / "no_such_dir" / "x.exr").string(), img), sim::InputError);
}

}  // namespace
}  // namespace seatwin::render
