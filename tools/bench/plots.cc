// SPDX-License-Identifier: BSD-3-Clause
#include "plots.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace mbfuse {
namespace {

const char* const kColors[] = {
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"};
constexpr double kWidth = 900, kHeight = 520, kMargin = 60;

struct Frame {
  double x0, x1, y0, y1;
  double X(double x) const {
    return kMargin + (x - x0) / std::max(x1 - x0, 1e-9) * (kWidth - 2 * kMargin);
  }
  double Y(double y) const {
    return kHeight - kMargin - (y - y0) / std::max(y1 - y0, 1e-9) * (kHeight - 2 * kMargin);
  }
};

std::string Header(const std::string& title,
                   const Frame& f,
                   const std::string& x_label,
                   const std::string& y_label) {
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << kHeight
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
       "fill='white'/>\n"
    << "<text x='" << kWidth / 2 << "' y='22' text-anchor='middle' font-size='15'>" << title
    << "</text>\n"
    << "<rect x='" << kMargin << "' y='" << kMargin << "' width='" << kWidth - 2 * kMargin
    << "' height='" << kHeight - 2 * kMargin << "' fill='none' stroke='#888'/>\n"
    << "<text x='" << kWidth / 2 << "' y='" << kHeight - 15 << "' text-anchor='middle'>" << x_label
    << "</text>\n"
    << "<text x='15' y='" << kHeight / 2 << "' transform='rotate(-90 15 " << kHeight / 2
    << ")' text-anchor='middle'>" << y_label << "</text>\n";
  for (int i = 0; i <= 4; ++i) {
    const double x = f.x0 + (f.x1 - f.x0) * i / 4, y = f.y0 + (f.y1 - f.y0) * i / 4;
    s << "<text x='" << f.X(x) << "' y='" << kHeight - kMargin + 16 << "' text-anchor='middle'>"
      << std::round(x * 100) / 100 << "</text>\n";
    if (y_label == "mode")
      continue;  // Rows, not a scale.
    s << "<text x='" << kMargin - 6 << "' y='" << f.Y(y) + 4 << "' text-anchor='end'>"
      << std::round(y * 1000) / 1000 << "</text>\n";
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

std::string Legend(const std::vector<std::string>& names) {
  std::ostringstream s;
  for (size_t i = 0; i < names.size(); ++i) {
    const double y = kMargin + 16 + 16 * i;
    s << "<line x1='" << kWidth - kMargin - 130 << "' y1='" << y - 4 << "' x2='"
      << kWidth - kMargin - 110 << "' y2='" << y - 4 << "' stroke='" << LegendColor(names, i)
      << "' stroke-width='3'/>"
      << "<text x='" << kWidth - kMargin - 104 << "' y='" << y << "'>" << names[i] << "</text>\n";
  }
  return s.str();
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

void WriteTopDownSvg(const std::string& path,
                     const std::string& title,
                     const std::vector<StampedPose>& truth,
                     const std::vector<PlotSeries>& series) {
  Frame f{1e9, -1e9, 1e9, -1e9};
  auto extend = [&](const Eigen::Vector3d& p) {
    f.x0 = std::min(f.x0, p.x()), f.x1 = std::max(f.x1, p.x()), f.y0 = std::min(f.y0, p.y()),
    f.y1 = std::max(f.y1, p.y());
  };
  for (const StampedPose& p : truth) extend(p.T_M_C.translation());
  if (truth.empty())
    return;
  // Equal scale on both axes, padded.
  const double span =
      std::max(f.x1 - f.x0, (f.y1 - f.y0) * (kWidth - 2 * kMargin) / (kHeight - 2 * kMargin)) *
          1.2 +
      0.2;
  const double cx = 0.5 * (f.x0 + f.x1), cy = 0.5 * (f.y0 + f.y1);
  const double span_y = span * (kHeight - 2 * kMargin) / (kWidth - 2 * kMargin);
  f = {cx - span / 2, cx + span / 2, cy - span_y / 2, cy + span_y / 2};
  std::ostringstream s;
  s << Header(title, f, "x [m] (model frame)", "y [m]");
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
  s << Legend(names);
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
