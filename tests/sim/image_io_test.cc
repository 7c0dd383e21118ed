#include "lotus/sim/image_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "lotus/core/error.h"
#include "support/test_support.h"

namespace lotus::sim {
namespace {

Image gradient(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &im.rgb[(static_cast<size_t>(y) * w + x) * 3];
      p[0] = static_cast<uint8_t>(x * 255 / (w - 1));
      p[1] = static_cast<uint8_t>(y * 255 / (h - 1));
      p[2] = 77;
    }
  return im;
}

TEST(ImageIo, PngRoundTrip) {
  test::TempDir dir;
  Image im = gradient(13, 7);
  write_png(dir / "a.png", im);
  Image back = read_png(dir / "a.png");
  EXPECT_EQ(back.width, 13);
  EXPECT_EQ(back.height, 7);
  EXPECT_EQ(back.rgb, im.rgb);
  EXPECT_THROW(read_png(dir / "missing.png"), Error);
  std::ofstream(dir / "junk.png") << "not a png";
  EXPECT_THROW(read_png(dir / "junk.png"), Error);
}

TEST(ImageIo, UprightFlipsRows) {
  // stored (bottom-up) 1x2 image: row 0 = bottom = red, row 1 = top = blue
  std::vector<uint8_t> stored = {255, 0, 0, 0, 0, 255};
  Image up = upright_image(stored.data(), 1, 2);
  EXPECT_EQ(up.rgb, (std::vector<uint8_t>{0, 0, 255, 255, 0, 0}));
}

TEST(ImageIo, ComposeAndScale) {
  Image a = gradient(4, 3), b = gradient(5, 5);
  Image s = side_by_side({a, b}, 2, 9);
  EXPECT_EQ(s.width, 4 + 2 + 5);
  EXPECT_EQ(s.height, 5);
  EXPECT_EQ(s.rgb[(4 * 11 + 0) * 3], 9);  // below the shorter image: background
  EXPECT_EQ(s.rgb[(0 * 11 + 6) * 3 + 2], 77);
  Image big = scale_up(a, 3);
  EXPECT_EQ(big.width, 12);
  EXPECT_EQ(big.rgb[(5 * 12 + 5) * 3], a.rgb[(1 * 4 + 1) * 3]);
}

TEST(ImageIo, GifHasFramesAndLoops) {
  test::TempDir dir;
  std::vector<Image> frames = {gradient(8, 8), gradient(8, 8), Image(8, 8)};
  write_gif(dir / "a.gif", frames, 7);
  std::ifstream in(dir / "a.gif", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 6), "GIF89a");
  EXPECT_NE(bytes.find("NETSCAPE2.0"), std::string::npos);
  size_t descriptors = 0;
  for (size_t p = bytes.find("\x21\xF9"); p != std::string::npos; p = bytes.find("\x21\xF9", p + 1)) ++descriptors;
  EXPECT_EQ(descriptors, 3u);  // one graphics control block per frame
  EXPECT_EQ(bytes.back(), ';');
  EXPECT_THROW(write_gif(dir / "b.gif", {}, 5), Error);
  EXPECT_THROW(write_gif(dir / "c.gif", {gradient(8, 8), gradient(4, 4)}, 5), Error);
}

}  // namespace
}  // namespace lotus::sim
