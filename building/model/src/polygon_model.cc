// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/polygon_model.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "cao_load.h"

namespace mbfuse {

namespace {

/// Newell's vector of a face: along its normal, twice its area long.
Eigen::Vector3d NewellVector(const PolygonModel& model, size_t i) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const auto& face = model.faces[i].vertices;
  for (size_t k = 0; k < face.size(); ++k) {
    n += model.points[face[k]].cross(model.points[face[(k + 1) % face.size()]]);
  }
  return n;
}

}  // namespace

Eigen::Vector3d PolygonModel::Normal(size_t i) const {
  const Eigen::Vector3d n = NewellVector(*this, i);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

double PolygonModel::Area(size_t i) const { return 0.5 * NewellVector(*this, i).norm(); }

std::vector<std::array<int, 2>> PolygonModel::Edges() const {
  std::set<std::array<int, 2>> edges;
  auto add = [&](int a, int b) { edges.insert({std::min(a, b), std::max(a, b)}); };
  for (const PolygonFace& face : faces) {
    for (size_t k = 0; k < face.vertices.size(); ++k) {
      add(face.vertices[k], face.vertices[(k + 1) % face.vertices.size()]);
    }
  }
  for (const auto& line : lines) add(line[0], line[1]);
  return {edges.begin(), edges.end()};
}

std::vector<std::array<Eigen::Vector3d, 2>> PolygonModel::EdgeSegments() const {
  std::vector<std::array<Eigen::Vector3d, 2>> segments;
  for (const auto& [a, b] : Edges()) segments.push_back({points[a], points[b]});
  return segments;
}

bool IsCaoFile(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".cao") == 0;
}

void ValidatePolygonModel(const PolygonModel& model, const std::string& where) {
  const int n = static_cast<int>(model.points.size());
  auto check = [&](int index, const std::string& what) {
    if (index < 0 || index >= n) {
      throw std::invalid_argument(where + ": " + what + " uses point " + std::to_string(index) +
                                  " (model has " + std::to_string(n) + " points)");
    }
  };
  for (size_t f = 0; f < model.faces.size(); ++f) {
    if (model.faces[f].vertices.size() < 3) {
      throw std::invalid_argument(where + ": face " + std::to_string(f) +
                                  " has fewer than 3 vertices");
    }
    for (int v : model.faces[f].vertices) check(v, "face " + std::to_string(f));
  }
  for (size_t l = 0; l < model.lines.size(); ++l) {
    check(model.lines[l][0], "line " + std::to_string(l));
    check(model.lines[l][1], "line " + std::to_string(l));
  }
}

namespace {

std::ofstream OpenForWriting(const std::string& path) {
  std::ofstream out(path);
  if (!out)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  out << std::setprecision(9);
  return out;
}

/// Whether nothing but spaces is left on the line: a count or a coordinate followed by more text
/// ("0F", "-0.08x") was read as the number before it, and ViSP's parser then choked on the file
/// ours accepted (found by fuzzing).
bool AtEnd(std::istringstream& words) {
  words >> std::ws;
  return words.eof();
}

/// After a face's indices only ViSP's options (name=..., useLod=...) may follow.
bool OnlyOptionsLeft(std::istringstream& words) {
  std::string option;
  while (words >> option) {
    if (option.find('=') == std::string::npos)
      return false;
  }
  return true;
}

/// Reads non-empty lines with '#' comments stripped, remembering line numbers for messages.
class CommentedLineReader {
 public:
  explicit CommentedLineReader(const std::string& path) : path_(path), in_(path) {
    if (!in_)
      throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  }

  bool Next(std::istringstream* words) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_number_;
      line = line.substr(0, line.find('#'));
      if (line.find_first_not_of(" \t\r") == std::string::npos)
        continue;
      words->clear();
      words->str(line);
      return true;
    }
    return false;
  }

  std::istringstream NextOrThrow(const std::string& what) {
    std::istringstream words;
    if (!Next(&words))
      throw Error("file ends before " + what);
    return words;
  }

  int ReadCount(const std::string& what) {
    std::istringstream words = NextOrThrow(what);
    int count = -1;
    if (!(words >> count) || count < 0 || !AtEnd(words))
      throw Error("expected the number of " + what + " alone on its line");
    return count;
  }

  std::runtime_error Error(const std::string& what) const {
    return std::runtime_error(path_ + ":" + std::to_string(line_number_) + ": " + what);
  }

 private:
  std::string path_;
  std::ifstream in_;
  int line_number_ = 0;
};

}  // namespace

void AppendModel(const PolygonModel& other, PolygonModel* model) {
  const int offset = static_cast<int>(model->points.size());
  model->points.insert(model->points.end(), other.points.begin(), other.points.end());
  for (PolygonFace face : other.faces) {
    for (int& v : face.vertices) v += offset;
    model->faces.push_back(face);
  }
  for (auto line : other.lines) model->lines.push_back({line[0] + offset, line[1] + offset});
}

void WriteCao(const std::string& path, const PolygonModel& model) {
  ValidatePolygonModel(model, path);
  std::ofstream out = OpenForWriting(path);
  out << "V1\n# 3D points (metres, model frame)\n" << model.points.size() << "\n";
  for (size_t i = 0; i < model.points.size(); ++i) {
    const auto& p = model.points[i];
    out << p.x() << ' ' << p.y() << ' ' << p.z() << "  # " << i << '\n';
  }
  out << "# 3D lines\n" << model.lines.size() << "\n";
  for (const auto& line : model.lines) out << line[0] << ' ' << line[1] << '\n';
  out << "# faces from lines\n0\n# faces from points (counter-clockwise seen from the camera "
         "side)\n"
      << model.faces.size() << "\n";
  for (const PolygonFace& face : model.faces) {
    out << face.vertices.size();
    for (int v : face.vertices) out << ' ' << v;
    if (!face.name.empty())
      out << " name=" << face.name;
    out << '\n';
  }
  out << "# cylinders\n0\n# circles\n0\n";
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

namespace {

/// ViSP's faces from lines: each is a loop of line indices, chained into a loop of vertices.
void ReadFacesFromLines(CommentedLineReader* reader, int line_count, PolygonModel* own) {
  const int faces_from_lines = reader->ReadCount("faces from lines");
  for (int i = 0; i < faces_from_lines; ++i) {
    std::istringstream face = reader->NextOrThrow("face " + std::to_string(i));
    int n = 0;
    if (!(face >> n) || n < 3)
      throw reader->Error("malformed face from lines");
    // Chain the face's lines into a vertex loop: each line shares a point with the next.
    std::vector<std::array<int, 2>> edges;
    for (int k = 0; k < n; ++k) {
      int index = -1;
      if (!(face >> index) || index < 0 || index >= line_count) {
        throw reader->Error("face uses a line that does not exist");
      }
      edges.push_back(own->lines[index]);
    }
    if (!OnlyOptionsLeft(face))
      throw reader->Error("face from lines has more indices than its count");
    PolygonFace polygon;
    int current = edges[0][1];
    polygon.vertices.push_back(edges[0][0]);
    for (int k = 1; k < n; ++k) {
      polygon.vertices.push_back(current);
      const auto& e = edges[k];
      if (e[0] == current) {
        current = e[1];
      } else if (e[1] == current) {
        current = e[0];
      } else {
        throw reader->Error("face lines do not form a loop");
      }
    }
    own->faces.push_back(polygon);
  }
}

void ReadFacesFromPoints(CommentedLineReader* reader, PolygonModel* own) {
  const int faces_from_points = reader->ReadCount("faces from points");
  for (int i = 0; i < faces_from_points; ++i) {
    std::istringstream face = reader->NextOrThrow("face " + std::to_string(i));
    int n = 0;
    if (!(face >> n) || n < 3)
      throw reader->Error("malformed face from points");
    PolygonFace polygon;
    for (int k = 0; k < n; ++k) {
      int index = -1;
      if (!(face >> index))
        throw reader->Error("face has fewer indices than its count");
      polygon.vertices.push_back(index);
    }
    std::string option;
    while (face >> option) {
      if (option.find('=') == std::string::npos)
        throw reader->Error("face from points has more indices than its count");
      if (option.rfind("name=", 0) == 0)
        polygon.name = option.substr(5);
    }
    own->faces.push_back(polygon);
  }
}

/// The optional cylinder and circle counts at the end, which must be 0.
void ReadNoCylindersOrCircles(CommentedLineReader* reader) {
  std::istringstream rest;
  if (reader->Next(&rest)) {
    int cylinders = 0;
    if (!(rest >> cylinders) || !AtEnd(rest))
      throw reader->Error("expected the number of cylinders");
    if (cylinders != 0)
      throw reader->Error("cylinders are not supported");
    if (reader->Next(&rest)) {
      int circles = 0;
      if (!(rest >> circles) || !AtEnd(rest))
        throw reader->Error("expected the number of circles");
      if (circles != 0)
        throw reader->Error("circles are not supported");
    }
  }
}

// `including`: the files whose load(...) lines led here, outermost first. A file that loads
// itself, directly or through others, would recurse until the stack overflows.
PolygonModel ReadCaoIncludedFrom(const std::string& path, std::vector<std::string>* including) {
  constexpr size_t kMaxLoadDepth = 32;
  const std::string canonical = std::filesystem::weakly_canonical(path).string();
  if (std::find(including->begin(), including->end(), canonical) != including->end()) {
    throw std::runtime_error(including->back() + ": load(\"" + path +
                             "\") closes a cycle of sub-models");
  }
  if (including->size() >= kMaxLoadDepth) {
    throw std::runtime_error(including->back() + ": sub-models nested deeper than " +
                             std::to_string(kMaxLoadDepth));
  }
  CommentedLineReader reader(path);
  {
    std::istringstream words = reader.NextOrThrow("the V1 header");
    std::string header;
    words >> header;
    if (header != "V1")
      throw reader.Error("expected 'V1', found '" + header + "'");
  }
  PolygonModel model;
  std::istringstream words = reader.NextOrThrow("the point count");
  // load("part.cao", t=[..], tu=[..]) lines include sub-models, placed, relative to this file's
  // folder unless absolute (as ViSP reads them: VispModelTest.PlacesSubModelsAsOurReaderDoes).
  while (words.str().find("load(") != std::string::npos) {
    const std::string line = words.str();
    internal::CaoLoad load;
    try {
      load = internal::ParseCaoLoad(line);
    } catch (const std::invalid_argument& e) {
      throw reader.Error(e.what());
    }
    const std::filesystem::path part =
        std::filesystem::path(path).parent_path() / std::filesystem::path(load.path);
    including->push_back(canonical);
    try {
      PolygonModel sub = ReadCaoIncludedFrom(part.string(), including);
      for (Eigen::Vector3d& p : sub.points) p = load.placement * p;
      AppendModel(sub, &model);
    } catch (const std::runtime_error& e) {
      throw reader.Error(std::string("in ") + line + ": " + e.what());
    }
    including->pop_back();
    words = reader.NextOrThrow("the point count");
  }
  PolygonModel own;
  int count = -1;
  if (!(words >> count) || count < 0 || !AtEnd(words))
    throw reader.Error("expected the number of points alone on its line");
  for (int i = 0; i < count; ++i) {
    std::istringstream point = reader.NextOrThrow("point " + std::to_string(i));
    Eigen::Vector3d p;
    if (!(point >> p.x() >> p.y() >> p.z()) || !AtEnd(point))
      throw reader.Error("malformed point (expected x y z)");
    own.points.push_back(p);
  }
  const int line_count = reader.ReadCount("lines");
  for (int i = 0; i < line_count; ++i) {
    std::istringstream line = reader.NextOrThrow("line " + std::to_string(i));
    std::array<int, 2> l{};
    if (!(line >> l[0] >> l[1]) || !AtEnd(line))
      throw reader.Error("malformed line (expected two point indices)");
    own.lines.push_back(l);
  }
  ReadFacesFromLines(&reader, line_count, &own);
  ReadFacesFromPoints(&reader, &own);
  ReadNoCylindersOrCircles(&reader);
  AppendModel(own, &model);
  try {
    ValidatePolygonModel(model, path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return model;
}

}  // namespace

PolygonModel ReadCao(const std::string& path) {
  std::vector<std::string> including;
  return ReadCaoIncludedFrom(path, &including);
}

void WriteVispInitFile(const std::string& path, const std::vector<Eigen::Vector3d>& points) {
  std::ofstream out = OpenForWriting(path);
  out << points.size() << "  # 3D points to click in the first image (metres, model frame)\n";
  for (const auto& p : points) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

std::vector<Eigen::Vector3d> ReadVispInitFile(const std::string& path) {
  CommentedLineReader reader(path);
  const int count = reader.ReadCount("3D points");
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    std::istringstream words = reader.NextOrThrow("point " + std::to_string(i));
    Eigen::Vector3d p;
    if (!(words >> p.x() >> p.y() >> p.z()) || !AtEnd(words))
      throw reader.Error("malformed 3D point (expected x y z)");
    points.push_back(p);
  }
  return points;
}

void WriteImagePoints(const std::string& path, const std::vector<Eigen::Vector2d>& points) {
  std::ofstream out = OpenForWriting(path);
  out << "# u v (pixels: column, row) of the .init points in the first image, same order\n";
  for (const auto& p : points) out << p.x() << ' ' << p.y() << '\n';
  if (!out)
    throw std::runtime_error("error while writing " + path);
}

std::vector<Eigen::Vector2d> ReadImagePoints(const std::string& path) {
  CommentedLineReader reader(path);
  std::vector<Eigen::Vector2d> points;
  std::istringstream words;
  while (reader.Next(&words)) {
    Eigen::Vector2d p;
    if (!(words >> p.x() >> p.y()) || !AtEnd(words))
      throw reader.Error("expected 'u v'");
    points.push_back(p);
  }
  return points;
}

namespace {

// Distance from p to the box [low, high] (0 inside).
double DistanceToBox(const Eigen::Vector3d& p,
                     const Eigen::Vector3d& low,
                     const Eigen::Vector3d& high) {
  return (low - p).cwiseMax(p - high).cwiseMax(0.0).norm();
}

}  // namespace

PolygonModel PartNear(const PolygonModel& model,
                      const Eigen::Vector3d& center,
                      double radius_m,
                      const VerticalBand& band) {
  PolygonModel part;
  std::vector<int> new_index(model.points.size(), -1);
  const auto keep = [&](int i) {
    if (new_index[static_cast<size_t>(i)] < 0) {
      new_index[static_cast<size_t>(i)] = static_cast<int>(part.points.size());
      part.points.push_back(model.points[static_cast<size_t>(i)]);
    }
    return new_index[static_cast<size_t>(i)];
  };
  const auto near = [&](const std::vector<int>& vertices) {
    Eigen::Vector3d low = model.points[static_cast<size_t>(vertices.front())], high = low;
    for (const int i : vertices) {
      low = low.cwiseMin(model.points[static_cast<size_t>(i)]);
      high = high.cwiseMax(model.points[static_cast<size_t>(i)]);
    }
    return DistanceToBox(center, low, high) <= radius_m && high.z() >= band.z_low &&
           low.z() <= band.z_high;
  };
  for (const PolygonFace& face : model.faces) {
    if (face.vertices.empty() || !near(face.vertices))
      continue;
    PolygonFace kept = face;
    for (int& i : kept.vertices) i = keep(i);
    part.faces.push_back(std::move(kept));
  }
  for (const std::array<int, 2>& line : model.lines) {
    if (near({line[0], line[1]}))
      part.lines.push_back({keep(line[0]), keep(line[1])});
  }
  return part;
}

PolygonModel TiledModel(
    const PolygonModel& model, int rooms, int storeys, double gap_m, double storey_height_m) {
  if (model.points.empty() || rooms < 1 || storeys < 1)
    throw std::invalid_argument("TiledModel: an empty model, or fewer than one room or storey");
  Eigen::Vector3d low = model.points.front(), high = low;
  for (const Eigen::Vector3d& p : model.points) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const Eigen::Vector3d extent = high - low;
  const double rise = storey_height_m > 0.0 ? storey_height_m : extent.z() + 0.3;
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(rooms))));
  PolygonModel building;
  for (int storey = 0; storey < storeys; ++storey) {
    for (int room = 0; room < rooms; ++room) {
      const Eigen::Vector3d offset((room % columns) * (extent.x() + gap_m),
                                   (room / columns) * (extent.y() + gap_m),
                                   storey * rise);
      PolygonModel copy = model;
      for (Eigen::Vector3d& p : copy.points) p += offset;
      AppendModel(copy, &building);
    }
  }
  return building;
}

}  // namespace mbfuse
