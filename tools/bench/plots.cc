// SPDX-License-Identifier: BSD-3-Clause
#include "plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mbfuse/model/model_section.h"

namespace mbfuse {
namespace {

const char* const kColors[] = {
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"};
// The legend has a column of its own right of the plot, so it never covers the data.
constexpr double kWidth = 1060, kHeight = 520, kMargin = 60, kLegendWidth = 160;
constexpr double kPlotRight = kWidth - kMargin - kLegendWidth;

struct Frame {
  double x0, x1, y0, y1;
  double X(double x) const {
    return kMargin + (x - x0) / std::max(x1 - x0, 1e-9) * (kPlotRight - kMargin);
  }
  double Y(double y) const {
    return kHeight - kMargin - (y - y0) / std::max(y1 - y0, 1e-9) * (kHeight - 2 * kMargin);
  }
};

// A tick label with as many decimals as the step needs (0.02 -> "0.04", 5 -> "10").
std::string TickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char buffer[32];
  std::snprintf(
      buffer, sizeof(buffer), "%.*f", decimals, std::abs(value) < step * 1e-6 ? 0.0 : value);
  return buffer;
}

std::string Header(const std::string& title,
                   const Frame& f,
                   const std::string& x_label,
                   const std::string& y_label) {
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << kHeight
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
       "fill='white'/>\n"
    << "<text x='" << (kMargin + kPlotRight) / 2 << "' y='22' text-anchor='middle' font-size='15'>"
    << title << "</text>\n"
    << "<rect x='" << kMargin << "' y='" << kMargin << "' width='" << kPlotRight - kMargin
    << "' height='" << kHeight - 2 * kMargin << "' fill='none' stroke='#888'/>\n"
    << "<text x='" << (kMargin + kPlotRight) / 2 << "' y='" << kHeight - 15
    << "' text-anchor='middle'>" << x_label << "</text>\n"
    << "<text x='15' y='" << kHeight / 2 << "' transform='rotate(-90 15 " << kHeight / 2
    << ")' text-anchor='middle'>" << y_label << "</text>\n";
  const std::vector<double> xs = RoundTicks(f.x0, f.x1, 6);
  for (const double x : xs) {
    s << "<line x1='" << f.X(x) << "' y1='" << kMargin << "' x2='" << f.X(x) << "' y2='"
      << kHeight - kMargin << "' stroke='#eee'/>"
      << "<text x='" << f.X(x) << "' y='" << kHeight - kMargin + 16 << "' text-anchor='middle'>"
      << TickLabel(x, xs.size() > 1 ? xs[1] - xs[0] : 1.0) << "</text>\n";
  }
  if (y_label != "mode") {  // Rows, not a scale.
    const std::vector<double> ys = RoundTicks(f.y0, f.y1, 6);
    for (const double y : ys) {
      s << "<line x1='" << kMargin << "' y1='" << f.Y(y) << "' x2='" << kPlotRight << "' y2='"
        << f.Y(y) << "' stroke='#eee'/>"
        << "<text x='" << kMargin - 6 << "' y='" << f.Y(y) + 4 << "' text-anchor='end'>"
        << TickLabel(y, ys.size() > 1 ? ys[1] - ys[0] : 1.0) << "</text>\n";
    }
  }
  return s.str();
}

const char* SeriesColor(size_t i) { return kColors[i % 7]; }

// The legend lists the ground truth first (black) when there is one, then the series in order.
const char* LegendColor(const std::vector<std::string>& names, size_t i) {
  if (names[0] == "ground truth")
    return i == 0 ? "black" : SeriesColor(i - 1);
  return SeriesColor(i);
}

// One row of the legend's column: a stroke and its name.
std::string LegendRow(size_t row,
                      const std::string& stroke,
                      const std::string& text_attributes,
                      const std::string& name) {
  std::ostringstream s;
  const double y = kMargin + 16 + 16 * row;
  s << "<line x1='" << kPlotRight + 12 << "' y1='" << y - 4 << "' x2='" << kPlotRight + 32
    << "' y2='" << y - 4 << "' " << stroke << "/>"
    << "<text x='" << kPlotRight + 38 << "' y='" << y << "'" << text_attributes << ">" << name
    << "</text>\n";
  return s.str();
}

std::string Legend(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += LegendRow(
        i, std::string("stroke='") + LegendColor(names, i) + "' stroke-width='3'", "", names[i]);
  return s;
}

// Text from a file (an IFC storey's name) as SVG text.
std::string Escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The floor plan's strokes: the storeys walked on dark, the others light and dashed.
std::string PlanStroke(bool walked) {
  return walked ? "stroke='#999' stroke-width='1.2'"
                : "stroke='#ccc' stroke-width='1' stroke-dasharray='4 3'";
}

// The floor plan's layers, under the series' names in the legend's column.
std::string PlanLegend(const std::vector<FloorPlanLayer>& layers, size_t rows_above) {
  std::string s;
  for (size_t i = 0; i < layers.size(); ++i)
    s += LegendRow(rows_above + 1 + i,
                   PlanStroke(layers[i].walked),
                   " font-size='10'",
                   Escaped(layers[i].name));
  return s;
}

void Write(const std::string& path, const std::string& svg) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write " + path);
  out << svg << "</svg>\n";
}

std::map<int64_t, Eigen::Vector3d> Positions(const std::vector<StampedPose>& poses) {
  std::map<int64_t, Eigen::Vector3d> p;
  for (const StampedPose& pose : poses) p[pose.t_ns] = pose.T_M_C.translation();
  return p;
}

}  // namespace

std::vector<double> RoundTicks(double lo, double hi, int target) {
  if (!(hi > lo) || target < 1)
    return {lo};
  // The step: 1, 2 or 5 times a power of ten, the one nearest (hi - lo) / target.
  const double raw = (hi - lo) / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double mantissa = raw / power;
  const double step = (mantissa < 1.5   ? 1.0
                       : mantissa < 3.0 ? 2.0
                       : mantissa < 7.0 ? 5.0
                                        : 10.0) *
                      power;
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1.0)
    ticks.push_back(k * step == 0.0 ? 0.0 : k * step);  // No "-0".
  return ticks;
}

std::vector<FloorPlanLayer> FloorPlan(const PolygonModel& model,
                                      const std::vector<Storey>& storeys,
                                      const std::vector<StampedPose>& truth) {
  // Where architects cut a plan: above the sills and below the door heads, so that walls,
  // doors and windows all show.
  constexpr double kCutAboveFloorM = 1.2;
  std::vector<FloorPlanLayer> layers;
  if (truth.empty())
    return layers;
  std::vector<double> heights;
  for (const StampedPose& pose : truth) heights.push_back(pose.T_M_C.translation().z());
  char name[160];
  for (size_t i = 0; i < storeys.size(); ++i) {
    const double floor = storeys[i].elevation_m;
    const double next = i + 1 < storeys.size() ? storeys[i + 1].elevation_m
                                               : std::numeric_limits<double>::infinity();
    const double cut = std::min(floor + kCutAboveFloorM, 0.5 * (floor + next));
    FloorPlanLayer layer;
    layer.lines = HorizontalSection(model, cut);
    if (layer.lines.empty())
      continue;  // Nothing stands there (a roof storey).
    layer.walked = std::any_of(
        heights.begin(), heights.end(), [&](double z) { return z >= floor && z < next; });
    std::snprintf(name, sizeof(name), "%s, cut at %.2f m", storeys[i].name.c_str(), cut);
    layer.name = name;
    layers.push_back(std::move(layer));
  }
  if (storeys.empty()) {
    std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    const double cut = heights[heights.size() / 2];
    FloorPlanLayer layer;
    layer.lines = HorizontalSection(model, cut);
    std::snprintf(name, sizeof(name), "model cut at %.2f m", cut);
    layer.name = name;
    if (!layer.lines.empty())
      layers.push_back(std::move(layer));
  }
  if (layers.empty() && !model.faces.empty())
    layers.push_back({"model from above", model.EdgeSegments(), true});
  return layers;
}

void WriteTopDownSvg(const std::string& path,
                     const std::string& title,
                     const std::vector<StampedPose>& truth,
                     const std::vector<PlotSeries>& series,
                     const std::vector<FloorPlanLayer>& floor_plan) {
  Frame f{1e9, -1e9, 1e9, -1e9};
  auto extend = [&](const Eigen::Vector3d& p) {
    f.x0 = std::min(f.x0, p.x()), f.x1 = std::max(f.x1, p.x()), f.y0 = std::min(f.y0, p.y()),
    f.y1 = std::max(f.y1, p.y());
  };
  for (const StampedPose& p : truth) extend(p.T_M_C.translation());
  if (truth.empty())
    return;
  for (const FloorPlanLayer& layer : floor_plan) {
    for (const auto& [a, b] : layer.lines) {
      extend(a);
      extend(b);
    }
  }
  // Equal scale on both axes, padded.
  const double plot_w = kPlotRight - kMargin, plot_h = kHeight - 2 * kMargin;
  const double span = std::max(f.x1 - f.x0, (f.y1 - f.y0) * plot_w / plot_h) * 1.1 + 0.2;
  const double cx = 0.5 * (f.x0 + f.x1), cy = 0.5 * (f.y0 + f.y1);
  const double span_y = span * plot_h / plot_w;
  f = {cx - span / 2, cx + span / 2, cy - span_y / 2, cy + span_y / 2};
  std::ostringstream s;
  s << Header(title, f, "x [m] (model frame)", "y [m]");
  // The building from above, under the trajectories: where in it each error happened. The
  // storeys walked on last, over the others.
  for (const bool walked : {false, true}) {
    for (const FloorPlanLayer& layer : floor_plan) {
      if (layer.walked != walked)
        continue;
      for (const auto& [a, b] : layer.lines) {
        s << "<line x1='" << f.X(a.x()) << "' y1='" << f.Y(a.y()) << "' x2='" << f.X(b.x())
          << "' y2='" << f.Y(b.y()) << "' " << PlanStroke(walked) << "/>";
      }
      s << '\n';
    }
  }
  auto polyline = [&](const std::vector<StampedPose>& poses, const char* color, double width) {
    s << "<polyline fill='none' stroke='" << color << "' stroke-width='" << width << "' points='";
    for (const StampedPose& p : poses)
      s << f.X(p.T_M_C.translation().x()) << ',' << f.Y(p.T_M_C.translation().y()) << ' ';
    s << "'/>\n";
  };
  polyline(truth, "black", 3.0);
  std::vector<std::string> names = {"ground truth"};
  for (size_t i = 0; i < series.size(); ++i) {
    polyline(series[i].poses, SeriesColor(i), 1.5);
    names.push_back(series[i].name);
  }
  s << Legend(names) << PlanLegend(floor_plan, names.size());
  Write(path, s.str());
}

void WriteErrorSvg(const std::string& path,
                   const std::string& title,
                   const std::vector<StampedPose>& truth,
                   const std::vector<PlotSeries>& series) {
  if (truth.empty())
    return;
  const auto gt = Positions(truth);
  const double t0 = truth.front().t_ns * 1e-9, t1 = truth.back().t_ns * 1e-9;
  std::vector<std::vector<std::pair<double, double>>> curves;
  double max_error = 0.01;
  for (const PlotSeries& s : series) {
    std::vector<std::pair<double, double>> curve;
    for (const StampedPose& p : s.poses) {
      const auto it = gt.find(p.t_ns);
      if (it == gt.end())
        continue;
      const double e = (p.T_M_C.translation() - it->second).norm();
      curve.emplace_back(p.t_ns * 1e-9, e);
    }
    curves.push_back(curve);
  }
  // Clip at the 98th percentile of all errors so one lost mode does not flatten the others.
  std::vector<double> all;
  for (const auto& c : curves) {
    for (const auto& [t, e] : c) all.push_back(e);
  }
  if (!all.empty()) {
    std::sort(all.begin(), all.end());
    max_error = std::max(max_error, all[static_cast<size_t>(0.98 * (all.size() - 1))]);
  }
  const Frame f{t0, t1, 0.0, max_error * 1.05};
  std::ostringstream s;
  s << Header(title, f, "time [s]", "position error [m]");
  std::vector<std::string> names;
  for (size_t i = 0; i < curves.size(); ++i) {
    s << "<polyline fill='none' stroke='" << SeriesColor(i) << "' stroke-width='1.5' points='";
    for (const auto& [t, e] : curves[i])
      s << f.X(t) << ',' << f.Y(std::min(e, max_error * 1.05)) << ' ';
    s << "'/>\n";
    names.push_back(series[i].name);
  }
  s << Legend(names);
  Write(path, s.str());
}

void WriteAvailabilitySvg(const std::string& path,
                          const std::string& title,
                          int64_t t0_ns,
                          int64_t t1_ns,
                          const std::vector<PlotSeries>& series) {
  const Frame f{t0_ns * 1e-9, t1_ns * 1e-9, 0.0, static_cast<double>(series.size())};
  std::ostringstream s;
  s << Header(title, f, "time [s]", "mode");
  for (size_t i = 0; i < series.size(); ++i) {
    const double y = f.Y(series.size() - i - 0.5);
    s << "<text x='" << kMargin + 4 << "' y='" << y - 10 << "'>" << series[i].name << "</text>\n";
    for (const StampedPose& p : series[i].poses) {
      s << "<rect x='" << f.X(p.t_ns * 1e-9) << "' y='" << y - 6
        << "' width='1.6' height='12' fill='" << SeriesColor(i) << "'/>";
    }
    s << '\n';
  }
  Write(path, s.str());
}

}  // namespace mbfuse
