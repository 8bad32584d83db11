#include "cellbench/report/svg_plot.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "cellbench/report/html_text.hpp"

namespace cellbench::report {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(SvgPlot, CircleRadiusIsInDataUnitsWithEqualAspect) {
  // 270 x 250 px: the plot area is 190 x 174 px (margins 64 + 16, 30 + 46). With both ranges
  // 20 units wide, equal aspect takes the smaller scale, 174 / 20 = 8.7 px per unit.
  SvgPlot p(270, 250);
  p.set_x_range(-10, 10).set_y_range(-10, 10).set_equal_aspect(true);
  p.add_circle("", 0.0, 0.0, 5.0, 1, "rp-sphere");
  const std::string svg = p.render();
  EXPECT_EQ(count(svg, "<circle class=\"rp-sphere\""), 1);
  EXPECT_NE(svg.find("data-r=\"5\""), std::string::npos) << svg;
  EXPECT_NE(svg.find(" r=\"43.50\""), std::string::npos) << svg;
}

TEST(SvgPlot, PointsLinesBarsAndEscapedText) {
  SvgPlot p(400, 300);
  p.set_id("x").set_title("a < b & \"c\"").set_x_label("s [mm]").set_y_label("d [mm]");
  p.add_points("pts <1>", {0, 1, 2}, {0, 1, 4}, 0);
  p.add_line("line", {0, 1, 2}, {1, 1, 1}, 2, true);
  p.add_hline("ref", 2.0, 3);
  const std::string svg = p.render();
  EXPECT_EQ(count(svg, "<circle class=\"pt\""), 3);
  EXPECT_EQ(count(svg, "<polyline class=\"ln\""), 1);
  EXPECT_EQ(count(svg, "<line class=\"ref\""), 1);
  EXPECT_NE(svg.find("a &lt; b &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_NE(svg.find("pts &lt;1&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("a < b"), std::string::npos);
  EXPECT_EQ(svg.find("http"), std::string::npos);
  EXPECT_NE(svg.find("clip-path=\"url(#x-clip)\""), std::string::npos);

  SvgPlot b(400, 300);
  b.add_bars({"p1", "p2", "p3"}, {0.1, 0.3, 0.2}, {false, true, false}, 0);
  const std::string bars = b.render();
  EXPECT_EQ(count(bars, "<rect class=\"bar\""), 2);
  EXPECT_EQ(count(bars, "<rect class=\"bar flagged\""), 1);
  EXPECT_NE(bars.find("data-value=\"0.3000\""), std::string::npos) << bars;
}

TEST(HtmlText, EscapesAndFormatsWithoutLocale) {
  EXPECT_EQ(html_escape("<a href='x'>&\"</a>"), "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;");
  EXPECT_EQ(fixed(1.23456, 3), "1.235");
  EXPECT_EQ(fixed(-0.0001, 3), "0.000");
  EXPECT_EQ(fixed(-2.5, 1), "-2.5");
  EXPECT_EQ(fixed(std::numeric_limits<double>::quiet_NaN(), 2), "-");
  EXPECT_EQ(readable(3.0), "3");
  EXPECT_EQ(readable(0.12345), "0.1235");
  EXPECT_EQ(readable(0.0001234), "1.23e-04");
}

}  // namespace
}  // namespace cellbench::report
