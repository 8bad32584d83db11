#include "cellbench/report/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "cellbench/report/html_text.hpp"

namespace cellbench::report {
namespace {

constexpr double kLeft = 64.0;
constexpr double kRight = 16.0;
constexpr double kTopPlain = 30.0;
constexpr double kTopLegend = 44.0;
constexpr double kBottom = 46.0;

/// Tick step of about `target` ticks over `span`: 1, 2 or 5 times a power of ten.
double nice_step(double span, int target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double m = f < 1.5 ? 1.0 : (f < 3.5 ? 2.0 : (f < 7.5 ? 5.0 : 10.0));
  return m * mag;
}

/// Decimals that show a tick step exactly.
int step_decimals(double step) {
  if (step >= 1.0) return 0;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9);
}

std::string px(double v) { return fixed(v, 1); }

}  // namespace

SvgPlot::SvgPlot(int width_px, int height_px) : width_(width_px), height_(height_px) {}

SvgPlot& SvgPlot::set_id(std::string id) {
  id_ = std::move(id);
  return *this;
}
SvgPlot& SvgPlot::set_title(std::string title) {
  title_ = std::move(title);
  return *this;
}
SvgPlot& SvgPlot::set_x_label(std::string label) {
  x_label_ = std::move(label);
  return *this;
}
SvgPlot& SvgPlot::set_y_label(std::string label) {
  y_label_ = std::move(label);
  return *this;
}
SvgPlot& SvgPlot::set_equal_aspect(bool on) {
  equal_aspect_ = on;
  return *this;
}
SvgPlot& SvgPlot::set_x_range(double lo, double hi) {
  fixed_x_ = true;
  x_lo_ = lo;
  x_hi_ = hi;
  return *this;
}
SvgPlot& SvgPlot::set_y_range(double lo, double hi) {
  fixed_y_ = true;
  y_lo_ = lo;
  y_hi_ = hi;
  return *this;
}
SvgPlot& SvgPlot::set_y_from_zero(bool on) {
  y_from_zero_ = on;
  return *this;
}

void SvgPlot::add_points(const std::string& label, const std::vector<double>& x,
                         const std::vector<double>& y, int colour) {
  series_.push_back({Series::Kind::kPoints, label, x, y, 0.0, colour, false, "pt"});
}
void SvgPlot::add_line(const std::string& label, const std::vector<double>& x,
                       const std::vector<double>& y, int colour, bool dashed) {
  series_.push_back({Series::Kind::kLine, label, x, y, 0.0, colour, dashed, "ln"});
}
void SvgPlot::add_circle(const std::string& label, double cx, double cy, double r, int colour,
                         const std::string& css_class) {
  series_.push_back({Series::Kind::kCircle, label, {cx}, {cy}, r, colour, true, css_class});
}
void SvgPlot::add_hline(const std::string& label, double y, int colour, bool dashed) {
  series_.push_back({Series::Kind::kHline, label, {}, {y}, 0.0, colour, dashed, "ref"});
}
void SvgPlot::add_bars(const std::vector<std::string>& categories,
                       const std::vector<double>& values, const std::vector<bool>& flagged,
                       int colour) {
  for (std::size_t i = 0; i < categories.size() && i < values.size(); ++i) {
    bars_.push_back({categories[i], values[i], i < flagged.size() && flagged[i]});
  }
  bar_colour_ = colour;
}

std::string SvgPlot::colour(int i) {
  static constexpr std::array<const char*, 10> kPalette{"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                        "#9467bd", "#8c564b", "#e377c2", "#17becf",
                                                        "#7f7f7f", "#bcbd22"};
  const auto n = static_cast<int>(kPalette.size());
  return kPalette[static_cast<std::size_t>(((i % n) + n) % n)];
}

std::string SvgPlot::render() const {
  // Data extent.
  double xlo = std::numeric_limits<double>::infinity();
  double xhi = -xlo;
  double ylo = xlo;
  double yhi = -xlo;
  const auto take = [&](double x, double y) {
    if (std::isfinite(x)) {
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
    }
    if (std::isfinite(y)) {
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
  };
  const bool bar_chart = !bars_.empty();
  if (bar_chart) {
    xlo = 0.0;
    xhi = static_cast<double>(bars_.size());
    for (const auto& b : bars_) take(std::numeric_limits<double>::quiet_NaN(), b.value);
  }
  for (const auto& s : series_) {
    switch (s.kind) {
      case Series::Kind::kPoints:
      case Series::Kind::kLine:
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) take(s.x[i], s.y[i]);
        break;
      case Series::Kind::kCircle:
        take(s.x[0] - s.r, s.y[0] - s.r);
        take(s.x[0] + s.r, s.y[0] + s.r);
        break;
      case Series::Kind::kHline:
        take(std::numeric_limits<double>::quiet_NaN(), s.y[0]);
        break;
    }
  }
  if (!std::isfinite(xlo)) {
    xlo = 0.0;
    xhi = 1.0;
  }
  if (!std::isfinite(ylo)) {
    ylo = 0.0;
    yhi = 1.0;
  }
  if (y_from_zero_ || bar_chart) {
    ylo = std::min(ylo, 0.0);
    yhi = std::max(yhi, 0.0);
  }
  if (xhi - xlo <= 0.0) {
    const double d = std::max(std::fabs(xlo) * 0.05, 1e-6);
    xlo -= d;
    xhi += d;
  }
  if (yhi - ylo <= 0.0) {
    const double d = std::max(std::fabs(ylo) * 0.05, 1e-6);
    ylo -= d;
    yhi += d;
  }
  if (!bar_chart) {
    const double mx = 0.05 * (xhi - xlo);
    xlo -= mx;
    xhi += mx;
  }
  {
    const double my = 0.05 * (yhi - ylo);
    if (!((y_from_zero_ || bar_chart) && ylo == 0.0)) ylo -= my;
    yhi += my;
  }
  if (fixed_x_) {
    xlo = x_lo_;
    xhi = x_hi_;
  }
  if (fixed_y_) {
    ylo = y_lo_;
    yhi = y_hi_;
  }
  bool has_legend = false;
  for (const auto& s : series_) has_legend = has_legend || !s.label.empty();
  const double top = has_legend ? kTopLegend : kTopPlain;
  const double pw = width_ - kLeft - kRight;
  const double ph = height_ - top - kBottom;
  double sx = pw / (xhi - xlo);
  double sy = ph / (yhi - ylo);
  if (equal_aspect_) {
    const double s = std::min(sx, sy);
    const double cx = 0.5 * (xlo + xhi);
    const double cy = 0.5 * (ylo + yhi);
    xlo = cx - 0.5 * pw / s;
    xhi = cx + 0.5 * pw / s;
    ylo = cy - 0.5 * ph / s;
    yhi = cy + 0.5 * ph / s;
    sx = s;
    sy = s;
  }
  const auto X = [&](double x) { return kLeft + (x - xlo) * sx; };
  const auto Y = [&](double y) { return top + ph - (y - ylo) * sy; };

  std::ostringstream o;
  o << "<svg id=\"" << html_escape(id_) << "\" class=\"plot\" width=\"" << width_ << "\" height=\""
    << height_ << "\" viewBox=\"0 0 " << width_ << " " << height_ << "\" role=\"img\" aria-label=\""
    << html_escape(title_) << "\">";
  o << "<title>" << html_escape(title_) << "</title>";
  o << "<rect class=\"frame\" x=\"" << px(kLeft) << "\" y=\"" << px(top) << "\" width=\"" << px(pw)
    << "\" height=\"" << px(ph) << "\" fill=\"#fff\" stroke=\"#999\"/>";
  o << "<defs><clipPath id=\"" << html_escape(id_) << "-clip\"><rect x=\"" << px(kLeft) << "\" y=\""
    << px(top) << "\" width=\"" << px(pw) << "\" height=\"" << px(ph) << "\"/></clipPath></defs>";

  // Ticks and grid.
  o << "<g class=\"axes\" font-size=\"11\" fill=\"#333\">";
  if (!bar_chart) {
    const double step = nice_step(xhi - xlo, std::max(3, static_cast<int>(pw / 70)));
    const int dec = step_decimals(step);
    for (double t = std::ceil(xlo / step) * step; t <= xhi + 1e-9 * step; t += step) {
      o << "<line x1=\"" << px(X(t)) << "\" y1=\"" << px(top) << "\" x2=\"" << px(X(t))
        << "\" y2=\"" << px(top + ph) << "\" stroke=\"#e4e4e4\"/>";
      o << "<text x=\"" << px(X(t)) << "\" y=\"" << px(top + ph + 14)
        << "\" text-anchor=\"middle\">" << fixed(t, dec) << "</text>";
    }
  } else {
    const bool rotate = bars_.size() > 12;
    for (std::size_t i = 0; i < bars_.size(); ++i) {
      const double x = X(static_cast<double>(i) + 0.5);
      if (rotate) {
        o << "<text x=\"" << px(x) << "\" y=\"" << px(top + ph + 8)
          << "\" text-anchor=\"end\" font-size=\"9\" transform=\"rotate(-60 " << px(x) << " "
          << px(top + ph + 8) << ")\">" << html_escape(bars_[i].category) << "</text>";
      } else {
        o << "<text x=\"" << px(x) << "\" y=\"" << px(top + ph + 14) << "\" text-anchor=\"middle\">"
          << html_escape(bars_[i].category) << "</text>";
      }
    }
  }
  {
    const double step = nice_step(yhi - ylo, std::max(3, static_cast<int>(ph / 45)));
    const int dec = step_decimals(step);
    for (double t = std::ceil(ylo / step) * step; t <= yhi + 1e-9 * step; t += step) {
      o << "<line x1=\"" << px(kLeft) << "\" y1=\"" << px(Y(t)) << "\" x2=\"" << px(kLeft + pw)
        << "\" y2=\"" << px(Y(t)) << "\" stroke=\"#e4e4e4\"/>";
      o << "<text x=\"" << px(kLeft - 5) << "\" y=\"" << px(Y(t) + 4) << "\" text-anchor=\"end\">"
        << fixed(t, dec) << "</text>";
    }
  }
  o << "</g>";
  if (!title_.empty()) {
    o << "<text class=\"title\" x=\"" << px(kLeft + pw / 2) << "\" y=\"18\" text-anchor=\"middle\""
      << " font-size=\"13\" font-weight=\"bold\">" << html_escape(title_) << "</text>";
  }
  if (!x_label_.empty()) {
    o << "<text x=\"" << px(kLeft + pw / 2) << "\" y=\"" << px(height_ - 6.0)
      << "\" text-anchor=\"middle\" font-size=\"12\">" << html_escape(x_label_) << "</text>";
  }
  if (!y_label_.empty()) {
    o << "<text x=\"14\" y=\"" << px(top + ph / 2) << "\" text-anchor=\"middle\" font-size=\"12\""
      << " transform=\"rotate(-90 14 " << px(top + ph / 2) << ")\">" << html_escape(y_label_)
      << "</text>";
  }

  o << "<g clip-path=\"url(#" << html_escape(id_) << "-clip)\">";
  for (std::size_t i = 0; i < bars_.size(); ++i) {
    const auto& b = bars_[i];
    const double x0 = X(static_cast<double>(i) + 0.15);
    const double x1 = X(static_cast<double>(i) + 0.85);
    const double y0 = Y(std::max(0.0, b.value));
    const double y1 = Y(std::min(0.0, b.value));
    o << "<rect class=\"bar" << (b.flagged ? " flagged" : "") << "\" data-value=\""
      << readable(b.value) << "\" x=\"" << px(x0) << "\" y=\"" << px(y0) << "\" width=\""
      << px(x1 - x0) << "\" height=\"" << px(std::max(0.5, y1 - y0)) << "\" fill=\""
      << (b.flagged ? "#d62728" : colour(bar_colour_)) << "\"><title>" << html_escape(b.category)
      << ": " << readable(b.value) << "</title></rect>";
  }
  for (const auto& s : series_) {
    const std::string c = colour(s.colour);
    switch (s.kind) {
      case Series::Kind::kPoints:
        o << "<g class=\"pts\" fill=\"" << c << "\">";
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          o << "<circle class=\"pt\" cx=\"" << px(X(s.x[i])) << "\" cy=\"" << px(Y(s.y[i]))
            << "\" r=\"2.5\"/>";
        }
        o << "</g>";
        break;
      case Series::Kind::kLine: {
        o << "<polyline class=\"ln\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.3\""
          << (s.dashed ? " stroke-dasharray=\"5 3\"" : "") << " points=\"";
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          o << px(X(s.x[i])) << "," << px(Y(s.y[i])) << " ";
        }
        o << "\"/>";
        break;
      }
      case Series::Kind::kCircle:
        o << "<circle class=\"" << html_escape(s.css_class) << "\" data-r=\"" << readable(s.r)
          << "\" cx=\"" << px(X(s.x[0])) << "\" cy=\"" << px(Y(s.y[0])) << "\" r=\""
          << fixed(s.r * sx, 2) << "\" fill=\"none\" stroke=\"" << c
          << "\" stroke-width=\"1.5\" stroke-dasharray=\"6 3\"/>";
        break;
      case Series::Kind::kHline:
        o << "<line class=\"ref\" x1=\"" << px(kLeft) << "\" y1=\"" << px(Y(s.y[0])) << "\" x2=\""
          << px(kLeft + pw) << "\" y2=\"" << px(Y(s.y[0])) << "\" stroke=\"" << c
          << "\" stroke-width=\"1.2\"" << (s.dashed ? " stroke-dasharray=\"6 3\"" : "") << "/>";
        break;
    }
  }
  o << "</g>";

  // Legend (labelled series only), top right inside the plot.
  std::vector<const Series*> legend;
  for (const auto& s : series_) {
    if (!s.label.empty()) legend.push_back(&s);
  }
  if (!legend.empty()) {
    // One row between the title and the plot area, so it never hides data.
    double lx = kLeft;
    const double ly = top - 4.0;
    o << "<g class=\"legend\" font-size=\"10\">";
    for (const Series* s : legend) {
      const std::string c = colour(s->colour);
      if (s->kind == Series::Kind::kPoints) {
        o << "<circle cx=\"" << px(lx + 8) << "\" cy=\"" << px(ly - 3) << "\" r=\"3\" fill=\"" << c
          << "\"/>";
      } else {
        o << "<line x1=\"" << px(lx) << "\" y1=\"" << px(ly - 3) << "\" x2=\"" << px(lx + 16)
          << "\" y2=\"" << px(ly - 3) << "\" stroke=\"" << c << "\" stroke-width=\"2\""
          << (s->dashed ? " stroke-dasharray=\"4 2\"" : "") << "/>";
      }
      o << "<text x=\"" << px(lx + 20) << "\" y=\"" << px(ly) << "\">" << html_escape(s->label)
        << "</text>";
      lx += 28.0 + 6.0 * static_cast<double>(s->label.size());
    }
    o << "</g>";
  }
  o << "</svg>";
  return o.str();
}

}  // namespace cellbench::report
