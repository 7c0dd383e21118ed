// The report's building blocks: HTML escaping and base64, colours, SVG charts, PCA.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "lotus/core/error.h"
#include "lotus/eval/pca.h"
#include "lotus/eval/report_html.h"
#include "lotus/eval/report_svg.h"

namespace lotus::eval {
namespace {

TEST(Html, EscapesMarkup) {
  EXPECT_EQ(html::escape("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(html::escape("plain"), "plain");
}

TEST(Html, Base64MatchesRfc4648Vectors) {
  // RFC 4648 section 10.
  const std::pair<const char*, const char*> v[] = {{"", ""},
                                                   {"f", "Zg=="},
                                                   {"fo", "Zm8="},
                                                   {"foo", "Zm9v"},
                                                   {"foob", "Zm9vYg=="},
                                                   {"fooba", "Zm9vYmE="},
                                                   {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, coded] : v) {
    EXPECT_EQ(html::base64_encode(plain), coded);
    EXPECT_EQ(html::base64_decode(coded), plain);
  }
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  EXPECT_EQ(html::base64_decode(html::base64_encode(bytes)), bytes);
  EXPECT_EQ(html::base64_encode("\xff\xfe"), "//4=");
  EXPECT_THROW(html::base64_decode("abc"), Error);
  EXPECT_THROW(html::base64_decode("ab!d"), Error);
  EXPECT_THROW(html::base64_decode("a=bc"), Error);
  EXPECT_EQ(html::data_uri("image/png", "foo"), "data:image/png;base64,Zm9v");
}

TEST(Html, NumbersAndColours) {
  EXPECT_EQ(html::percent(0.8567), "85.7");
  EXPECT_EQ(html::percent(1.0), "100.0");
  EXPECT_EQ(std::stod(html::exact(0.1 + 0.2)), 0.1 + 0.2);
  EXPECT_EQ(html::rate_color(0), "#440154");  // viridis ends
  EXPECT_EQ(html::rate_color(1), "#fde725");
  EXPECT_EQ(html::text_color_on("#fde725"), "#111111");
  EXPECT_EQ(html::text_color_on("#440154"), "#ffffff");
  std::set<std::string> colours;
  for (int k = 0; k < 60; ++k) colours.insert(html::skill_color(k));
  EXPECT_EQ(colours.size(), 60u);
  EXPECT_EQ(colours.count(html::skill_color(-1)), 0u);  // "no skill" differs from every skill
  EXPECT_NE(html::skill_chip(3, "a<b").find("title=\"a&lt;b\""), std::string::npos);
}

TEST(Svg, RunsOfPerStepSkills) {
  auto r = svg::runs_of({2, 2, 0, 0, 0, -1, 2});
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].start, 0);
  EXPECT_EQ(r[0].end, 2);
  EXPECT_EQ(r[1].skill, 0);
  EXPECT_EQ(r[1].end, 5);
  EXPECT_EQ(r[2].skill, -1);
  EXPECT_EQ(r[3].start, 6);
  EXPECT_TRUE(svg::runs_of({}).empty());
}

TEST(Svg, TimelineKeyframesDoNotOverlap) {
  std::vector<svg::Keyframe> keys;
  for (int f : {0, 1, 2, 3, 50, 98, 99}) keys.push_back({f, "data:image/png;base64,AAAA"});
  const int width = 400, thumb = 48;
  std::string s = svg::timeline({{0, 50, 0}, {50, 100, 1}}, 100, keys, width, thumb);
  std::regex re("<image class=\"keyframe\" x=\"([0-9.]+)\" y=\"0\" width=\"(\\d+)\"");
  std::vector<double> xs;
  int w = 0;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it) {
    xs.push_back(std::stod((*it)[1]));
    w = std::stoi((*it)[2]);
  }
  ASSERT_EQ(xs.size(), keys.size());
  EXPECT_LE(w, thumb);
  for (size_t i = 0; i + 1 < xs.size(); ++i) EXPECT_GE(xs[i + 1], xs[i] + w - 1e-9) << i;
  EXPECT_GE(xs.front(), 0);
  EXPECT_LE(xs.back() + w, width);
  EXPECT_NE(s.find("data-skill=\"1\""), std::string::npos);
}

TEST(Svg, HeatmapAndBars) {
  std::string h = svg::heatmap({"s0", "s1"}, {"a", "b<c"}, {{0.5, std::nullopt}, {0.25, 1.0}}, {0, 1});
  EXPECT_NE(h.find("data-row=\"0\" data-col=\"0\" data-value=\"0.5\""), std::string::npos);
  EXPECT_NE(h.find("class=\"cell empty\" data-row=\"0\" data-col=\"1\""), std::string::npos);
  EXPECT_NE(h.find("b&lt;c"), std::string::npos);
  EXPECT_NE(h.find(">100.0<"), std::string::npos);
  std::string b = svg::bar_chart("FWT", {{"x", "#000000", 0.5, 0.1, ""}, {"y", "#111111", 0.2, 0, ""}}, 1.0, "percent",
                                 100, "%.0f");
  EXPECT_EQ(std::count(b.begin(), b.end(), '\n'), 0);
  size_t whiskers = 0;
  for (size_t p = b.find("class=\"whisker\""); p != std::string::npos; p = b.find("class=\"whisker\"", p + 1))
    ++whiskers;
  EXPECT_EQ(whiskers, 1u);  // no whisker for a zero error
  // The axis is rounded up to a round step: 22% -> ticks every 5% up to 25%.
  std::string r = svg::bar_chart("NBT", {{"x", "#000000", 0.2, 0.02, ""}}, 0.22, "percent", 100, "%.0f");
  EXPECT_NE(r.find(">25</text>"), std::string::npos) << r;
  EXPECT_NE(r.find(">5</text>"), std::string::npos);
  EXPECT_EQ(r.find(">30</text>"), std::string::npos);
}

TEST(Pca, HandComputedExample) {
  // Points (2,0), (0,1), (-2,0), (0,-1): mean 0, covariance diag(8/3, 2/3).
  Eigen::MatrixXd x(4, 2);
  x << 2, 0, 0, 1, -2, 0, 0, -1;
  Pca p = pca(x, 2);
  EXPECT_NEAR(p.variance(0), 8.0 / 3, 1e-12);
  EXPECT_NEAR(p.variance(1), 2.0 / 3, 1e-12);
  EXPECT_NEAR(p.total_variance, 10.0 / 3, 1e-12);
  EXPECT_NEAR(p.explained(0), 0.8, 1e-12);
  EXPECT_NEAR(p.axes(0, 0), 1, 1e-12);  // oriented: largest loading positive
  EXPECT_NEAR(p.axes(1, 1), 1, 1e-12);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p.coords(i, 0), x(i, 0), 1e-12);
    EXPECT_NEAR(p.coords(i, 1), x(i, 1), 1e-12);
  }
}

// Rows a_i * u + b_i * v + offset with orthonormal u, v and var(a) > var(b): PCA recovers u and v
// and the coordinates (a_i - mean a, b_i - mean b), through the covariance (n > d) and the Gram
// matrix (n < d).
void check_known_axes(int n, int d) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(d), v = Eigen::VectorXd::Zero(d), offset(d);
  u(0) = 0.6, u(1) = 0.8;
  v(0) = -0.8, v(1) = 0.6;
  for (int c = 0; c < d; ++c) offset(c) = 0.5 * c - 3;
  Eigen::MatrixXd x(n, d);
  std::vector<double> a(n), b(n);
  double ma = 0, mb = 0;
  for (int i = 0; i < n; ++i) {
    a[i] = 3.0 * std::sin(1.3 * i + 0.2) + 0.1 * i;
    b[i] = 0.7 * std::cos(2.1 * i);
    ma += a[i] / n, mb += b[i] / n;
  }
  // Make b uncorrelated with a in the sample (else the sample's axes are rotated away from u, v).
  double ab = 0, aa = 0;
  for (int i = 0; i < n; ++i) ab += (a[i] - ma) * (b[i] - mb), aa += (a[i] - ma) * (a[i] - ma);
  for (int i = 0; i < n; ++i) b[i] -= ab / aa * (a[i] - ma);
  for (int i = 0; i < n; ++i) x.row(i) = (a[i] * u + b[i] * v + offset).transpose();
  Pca p = pca(x, 3);
  // u's largest loading (0.8) is positive; v's largest (-0.8) is negative, so v comes out as -v.
  EXPECT_NEAR((p.axes.col(0) - u).norm(), 0, 1e-9) << n << "x" << d;
  EXPECT_NEAR((p.axes.col(1) + v).norm(), 0, 1e-9) << n << "x" << d;
  double va = 0, vb = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(p.coords(i, 0), a[i] - ma, 1e-9);
    EXPECT_NEAR(p.coords(i, 1), -(b[i] - mb), 1e-9);
    EXPECT_NEAR(p.coords(i, 2), 0, 1e-9);
    va += (a[i] - ma) * (a[i] - ma) / (n - 1), vb += (b[i] - mb) * (b[i] - mb) / (n - 1);
  }
  EXPECT_NEAR(p.variance(0), va, 1e-9);
  EXPECT_NEAR(p.variance(1), vb, 1e-9);
  EXPECT_EQ(p.variance(2), 0.0);
  EXPECT_NEAR(p.explained(0) + p.explained(1), 1, 1e-9);
}

TEST(Pca, RecoversKnownAxesBothWays) {
  check_known_axes(40, 5);
  check_known_axes(8, 30);
}

TEST(Pca, DegenerateAndBadInput) {
  Eigen::MatrixXd same = Eigen::MatrixXd::Constant(5, 3, 2.0);
  Pca p = pca(same, 2);
  EXPECT_EQ(p.coords.rows(), 5);
  EXPECT_EQ(p.coords.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(p.explained(0), 0.0);
  EXPECT_THROW(pca(Eigen::MatrixXd(0, 3)), Error);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(3, 2);
  bad(1, 1) = std::nan("");
  EXPECT_THROW(pca(bad), Error);
}

}  // namespace
}  // namespace lotus::eval
