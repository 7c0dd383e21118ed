// The report's image helpers (report_image.h): PNG bytes, area resize, GIF inspection. PNG bytes
// are read back with lotus/sim's libpng reader, GIFs are made with lotus/sim's writer and also
// checked against giflib's own slurping decoder.
#include "lotus/eval/report_image.h"

#include <gif_lib.h>
#include <gtest/gtest.h>

#include <cstring>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::eval {
namespace {

sim::Image pattern(int w, int h, int seed) {
  sim::Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.rgb.data() + (static_cast<size_t>(y) * w + x) * 3;
      p[0] = static_cast<uint8_t>(17 * x + seed);
      p[1] = static_cast<uint8_t>(29 * y + 3 * seed);
      p[2] = static_cast<uint8_t>((x * y + seed) % 256);
    }
  return im;
}

uint8_t px(const sim::Image& im, int x, int y, int c) {
  return im.rgb[(static_cast<size_t>(y) * im.width + x) * 3 + c];
}
uint8_t& px(sim::Image& im, int x, int y, int c) { return im.rgb[(static_cast<size_t>(y) * im.width + x) * 3 + c]; }

TEST(ReportImage, PngBytesRoundTrip) {
  sim::Image im = pattern(13, 7, 5);
  std::string png = png_bytes(im);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
  test::TempDir d;
  files::write_text_atomic(d / "a.png", png);
  sim::Image back = sim::read_png(d / "a.png");
  EXPECT_EQ(back.width, 13);
  EXPECT_EQ(back.height, 7);
  EXPECT_EQ(back.rgb, im.rgb);
  EXPECT_THROW(png_bytes(sim::Image()), Error);
}

TEST(ReportImage, ResizeAveragesAreas) {
  // 4x4 -> 2x2: each output pixel is the mean of a 2x2 block.
  sim::Image im(4, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) px(im, x, y, 0) = static_cast<uint8_t>(10 * x + 100 * (y / 2));
  sim::Image r = resize_area(im, 2, 2);
  EXPECT_EQ(px(r, 0, 0, 0), 5);   // (0 + 10) / 2
  EXPECT_EQ(px(r, 1, 0, 0), 25);  // (20 + 30) / 2
  EXPECT_EQ(px(r, 0, 1, 0), 105);
  // 3 -> 2 columns: output 0 covers source [0, 1.5): (0 * 1 + 10 * 0.5) / 1.5 = 3.33; output 1
  // covers [1.5, 3): (10 * 0.5 + 20 * 1) / 1.5 = 16.67.
  sim::Image g(3, 1);
  for (int x = 0; x < 3; ++x) px(g, x, 0, 1) = static_cast<uint8_t>(10 * x);
  sim::Image h = resize_area(g, 2, 1);
  EXPECT_EQ(px(h, 0, 0, 1), 3);
  EXPECT_EQ(px(h, 1, 0, 1), 17);
  // Upsampling repeats pixels.
  sim::Image u = resize_area(g, 6, 2);
  EXPECT_EQ(px(u, 0, 1, 1), 0);
  EXPECT_EQ(px(u, 3, 0, 1), 10);
  EXPECT_EQ(px(u, 5, 1, 1), 20);
  EXPECT_THROW(resize_area(g, 0, 1), Error);
}

struct Reader {
  const std::string* s;
  size_t pos = 0;
};
int read_fn(GifFileType* g, GifByteType* buf, int n) {
  auto* r = static_cast<Reader*>(g->UserData);
  size_t k = std::min<size_t>(static_cast<size_t>(n), r->s->size() - r->pos);
  std::memcpy(buf, r->s->data() + r->pos, k);
  r->pos += k;
  return static_cast<int>(k);
}

TEST(ReportImage, InspectGifCountsFramesAndDelays) {
  test::TempDir d;
  std::vector<sim::Image> frames = {pattern(16, 12, 1), pattern(16, 12, 2), pattern(16, 12, 3)};
  sim::write_gif(d / "ep.gif", frames, 7);
  std::string gif = files::read_text(d / "ep.gif");
  GifInfo info = inspect_gif(gif, "ep.gif");
  EXPECT_EQ(info.width, 16);
  EXPECT_EQ(info.height, 12);
  EXPECT_EQ(info.frames, 3);
  EXPECT_NEAR(info.seconds, 0.21, 1e-9);
  // giflib's decoder agrees.
  Reader rd{&gif};
  int err = 0;
  GifFileType* g = DGifOpen(&rd, read_fn, &err);
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(DGifSlurp(g), GIF_OK);
  EXPECT_EQ(g->ImageCount, info.frames);
  EXPECT_EQ(g->SWidth, info.width);
  DGifCloseFile(g, &err);
}

TEST(ReportImage, BadGifsNameTheSource) {
  auto expect = [](const std::string& bytes, const std::string& text) {
    try {
      inspect_gif(bytes, "stage_0/eval/t_ep0.gif");
      FAIL() << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("stage_0/eval/t_ep0.gif: " + text), std::string::npos) << e.what();
    }
  };
  expect("hello", "not a GIF image");
  test::TempDir d;
  sim::write_gif(d / "a.gif", {pattern(8, 8, 1), pattern(8, 8, 2)}, 10);
  std::string gif = files::read_text(d / "a.gif");
  expect(gif.substr(0, gif.size() - 20), "broken GIF");
  expect(gif.substr(0, 13), "broken GIF");
}

}  // namespace
}  // namespace lotus::eval
