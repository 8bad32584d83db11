#pragma once

#include <string>
#include <vector>

namespace cellbench::report {

/// A small inline-SVG chart: scatter points, polylines, circles in data units, horizontal
/// reference lines, or a bar chart over categories; axes with "nice" ticks, axis labels, title
/// and legend. Everything is in the returned string (no scripts, fonts or external references);
/// numbers are written locale-independently and all text is HTML-escaped.
///
/// Marks carry CSS classes so tests and stylesheets can find them: points `pt`, lines `ln`,
/// circles the class given to add_circle(), bars `bar` (`bar flagged` for highlighted ones);
/// circles also carry `data-r` (the radius in data units) and bars `data-value`.
class SvgPlot {
 public:
  SvgPlot(int width_px, int height_px);

  /// The element id (unique within the page; its clip path is named after it).
  SvgPlot& set_id(std::string id);
  SvgPlot& set_title(std::string title);
  SvgPlot& set_x_label(std::string label);
  SvgPlot& set_y_label(std::string label);
  /// One data unit is as long on x as on y (circles stay round): the ranges are widened.
  SvgPlot& set_equal_aspect(bool on);
  /// Fixed axis ranges instead of the data's extent (plus 5 %).
  SvgPlot& set_x_range(double lo, double hi);
  SvgPlot& set_y_range(double lo, double hi);
  /// y from 0 (bar charts and speeds).
  SvgPlot& set_y_from_zero(bool on);

  void add_points(const std::string& label, const std::vector<double>& x,
                  const std::vector<double>& y, int colour);
  void add_line(const std::string& label, const std::vector<double>& x,
                const std::vector<double>& y, int colour, bool dashed = false);
  void add_circle(const std::string& label, double cx, double cy, double r, int colour,
                  const std::string& css_class);
  void add_hline(const std::string& label, double y, int colour, bool dashed = true);
  /// A bar chart: one bar per category; `flagged` bars are drawn hatched-red (e.g. rejected).
  void add_bars(const std::vector<std::string>& categories, const std::vector<double>& values,
                const std::vector<bool>& flagged, int colour);

  /// The `<svg>` element (width/height in px and a viewBox, so it scales with the page).
  [[nodiscard]] std::string render() const;

  /// The colour of palette index `i` (cycled), as "#rrggbb".
  [[nodiscard]] static std::string colour(int i);

 private:
  struct Series {
    enum class Kind { kPoints, kLine, kCircle, kHline } kind = Kind::kPoints;
    std::string label;
    std::vector<double> x;
    std::vector<double> y;
    double r = 0.0;
    int colour = 0;
    bool dashed = false;
    std::string css_class;
  };
  struct Bar {
    std::string category;
    double value = 0.0;
    bool flagged = false;
  };

  int width_;
  int height_;
  std::string id_ = "plot";
  std::string title_;
  std::string x_label_;
  std::string y_label_;
  bool equal_aspect_ = false;
  bool y_from_zero_ = false;
  bool fixed_x_ = false;
  bool fixed_y_ = false;
  double x_lo_ = 0.0;
  double x_hi_ = 1.0;
  double y_lo_ = 0.0;
  double y_hi_ = 1.0;
  std::vector<Series> series_;
  std::vector<Bar> bars_;
  int bar_colour_ = 0;
};

}  // namespace cellbench::report
