// SPDX-License-Identifier: BSD-3-Clause
// A tiny IFC4 building written by hand, for the importer's tests: one storey, a 4 m x 3 m room
// inside four 0.2 m walls 2.5 m high on a 0.2 m slab, a 1 m x 2.1 m door in the south wall
// (x in [1, 2], its leaf 5 cm thick, 10 cm inside the wall), a 1 m x 1 m window in the east wall
// (y in [1, 2], z in [1, 2]), an IfcSpace, a table (furniture), and on request a ceiling slab.
// In its own frame:
//   south wall x [0, 4]      y [-0.2, 0]   north wall x [0, 4]      y [3, 3.2]
//   west wall  x [-0.2, 0]   y [-0.2, 3.2] east wall  x [4, 4.2]    y [-0.2, 3.2]
//   slab       x [-0.2, 4.2] y [-0.2, 3.2] z [-0.2, 0]
// The site's placement moves all of it: a yaw about z and a translation.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace mbfuse::testing {

struct IfcRoomOptions {
  bool millimetres = false;  ///< The file's length unit (every length written in it).
  double site_yaw_deg = 0;   ///< The site's placement, which every element's placement sits in.
  double site_x = 0, site_y = 0, site_z = 0;  ///< Metres.
  bool ceiling = false;                       ///< A 0.2 m slab on the walls (z in [2.5, 2.7]).
  /// The floor slab extruded down from z = 0, as Revit writes slabs, instead of up from -0.2.
  bool slab_extruded_down = false;
};

class IfcRoomWriter {
 public:
  explicit IfcRoomWriter(const IfcRoomOptions& o) : o_(o), unit_(o.millimetres ? 1000.0 : 1.0) {}

  std::string Text() {
    out_ << "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('ViewDefinition [DesignTransferView]'),"
            "'2;1');\nFILE_NAME('room.ifc','2026-12-17T00:00:00',(''),(''),'mbfuse tests','','');"
            "\nFILE_SCHEMA(('IFC4'));\nENDSEC;\nDATA;\n";
    Line("#1=IFCPROJECT('0YvctVUKr0kugbFTf53O9L',$,'Room',$,$,$,$,(#20),#10);");
    Line(std::string("#10=IFCUNITASSIGNMENT((#11));\n#11=IFCSIUNIT(*,.LENGTHUNIT.,") +
         (o_.millimetres ? ".MILLI." : "$") + ",.METRE.);");
    Line("#20=IFCGEOMETRICREPRESENTATIONCONTEXT($,'Model',3,1.E-05,#21,$);");
    Line("#21=IFCAXIS2PLACEMENT3D(#22,$,$);\n#22=IFCCARTESIANPOINT((0.,0.,0.));");
    Line("#23=IFCDIRECTION((0.,0.,1.));\n#24=IFCDIRECTION((0.,0.,-1.));");
    const double yaw = o_.site_yaw_deg * M_PI / 180.0;
    Line("#30=IFCSITE('1YvctVUKr0kugbFTf53O9L',$,'Site',$,$,#31,$,$,.ELEMENT.,$,$,$,$,$);");
    Line("#31=IFCLOCALPLACEMENT($,#32);\n#32=IFCAXIS2PLACEMENT3D(#33,#23,#34);");
    Line("#33=IFCCARTESIANPOINT((" + L(o_.site_x) + "," + L(o_.site_y) + "," + L(o_.site_z) +
         "));");
    Line("#34=IFCDIRECTION((" + N(std::cos(yaw)) + "," + N(std::sin(yaw)) + ",0.));");
    Line("#40=IFCBUILDING('2YvctVUKr0kugbFTf53O9L',$,'Building',$,$,#41,$,$,.ELEMENT.,$,$,$);");
    Line("#41=IFCLOCALPLACEMENT(#31,#21);");
    Line(
        "#50=IFCBUILDINGSTOREY('3YvctVUKr0kugbFTf53O9L',$,'Ground "
        "floor',$,$,#51,$,$,.ELEMENT.,0.);");
    Line("#51=IFCLOCALPLACEMENT(#41,#21);");
    Line("#60=IFCRELAGGREGATES('4YvctVUKr0kugbFTf53O9L',$,$,$,#1,(#30));");
    Line("#61=IFCRELAGGREGATES('5YvctVUKr0kugbFTf53O9L',$,$,$,#30,(#40));");
    Line("#62=IFCRELAGGREGATES('6YvctVUKr0kugbFTf53O9L',$,$,$,#40,(#50));");
    const int south = Element("IFCWALL", "South wall", {0, -0.2, 0}, {4, 0, 2.5}, ",$,$");
    const int north = Element("IFCWALL", "North wall", {0, 3, 0}, {4, 3.2, 2.5}, ",$,$");
    const int west = Element("IFCWALL", "West wall", {-0.2, -0.2, 0}, {0, 3.2, 2.5}, ",$,$");
    const int east = Element("IFCWALL", "East wall", {4, -0.2, 0}, {4.2, 3.2, 2.5}, ",$,$");
    const int slab = Element(
        "IFCSLAB", "Floor", {-0.2, -0.2, -0.2}, {4.2, 3.2, 0}, ",$,.FLOOR.", o_.slab_extruded_down);
    const int ceiling =
        o_.ceiling ? Element("IFCSLAB", "Ceiling", {-0.2, -0.2, 2.5}, {4.2, 3.2, 2.7}, ",$,.ROOF.")
                   : 0;
    const int door_opening =
        Element("IFCOPENINGELEMENT", "Door opening", {1, -0.3, 0}, {2, 0.1, 2.1}, ",$,.OPENING.");
    const int window_opening =
        Element("IFCOPENINGELEMENT", "Window opening", {3.9, 1, 1}, {4.3, 2, 2}, ",$,.OPENING.");
    const int door = Element("IFCDOOR",
                             "Door",
                             {1, -0.15, 0},
                             {2, -0.1, 2.1},
                             ",$," + L(2.1) + "," + L(1) + ",.DOOR.,.SINGLE_SWING_LEFT.,$");
    const int window = Element("IFCWINDOW",
                               "Window",
                               {4.05, 1, 1},
                               {4.15, 2, 2},
                               ",$," + L(1) + "," + L(1) + ",.WINDOW.,.SINGLE_PANEL.,$");
    const int table = Element("IFCFURNISHINGELEMENT", "Table", {1.5, 1, 0}, {2.5, 2, 0.75}, ",$");
    const int space = Element("IFCSPACE", "Room", {0, 0, 0}, {4, 3, 2.5}, ",$,.ELEMENT.,.SPACE.,$");
    Line("#" + std::to_string(++id_) + "=IFCRELVOIDSELEMENT('7YvctVUKr0kugbFTf53O9L',$,$,$,#" +
         std::to_string(south) + ",#" + std::to_string(door_opening) + ");");
    Line("#" + std::to_string(++id_) + "=IFCRELVOIDSELEMENT('8YvctVUKr0kugbFTf53O9L',$,$,$,#" +
         std::to_string(east) + ",#" + std::to_string(window_opening) + ");");
    Line("#" + std::to_string(++id_) +
         "=IFCRELCONTAINEDINSPATIALSTRUCTURE("
         "'9YvctVUKr0kugbFTf53O9L',$,$,$,(#" +
         std::to_string(south) + ",#" + std::to_string(north) + ",#" + std::to_string(west) + ",#" +
         std::to_string(east) + ",#" + std::to_string(slab) + ",#" + std::to_string(door) + ",#" +
         std::to_string(window) + ",#" + std::to_string(table) +
         (ceiling ? ",#" + std::to_string(ceiling) : "") + "),#50);");
    Line("#" + std::to_string(++id_) + "=IFCRELAGGREGATES('AYvctVUKr0kugbFTf53O9L',$,$,$,#50,(#" +
         std::to_string(space) + "));");
    out_ << "ENDSEC;\nEND-ISO-10303-21;\n";
    return out_.str();
  }

 private:
  struct Point {
    double x, y, z;
  };

  /// An element whose body is the box [lo, hi] (an extruded rectangle), placed in the storey.
  /// `tail` holds the attributes after Representation (Tag and the class's own).
  int Element(const std::string& ifc_class,
              const std::string& name,
              Point lo,
              Point hi,
              const std::string& tail,
              bool downwards = false) {
    const int profile_point = ++id_, profile_axes = ++id_, profile = ++id_;
    const int base_point = ++id_, base = ++id_, solid = ++id_, shape = ++id_, product = ++id_;
    const int placement = ++id_, element = ++id_;
    Line(Ref(profile_point) + "=IFCCARTESIANPOINT((" + L((lo.x + hi.x) / 2) + "," +
         L((lo.y + hi.y) / 2) + "));");
    Line(Ref(profile_axes) + "=IFCAXIS2PLACEMENT2D(" + Ref(profile_point) + ",$);");
    Line(Ref(profile) + "=IFCRECTANGLEPROFILEDEF(.AREA.,$," + Ref(profile_axes) + "," +
         L(hi.x - lo.x) + "," + L(hi.y - lo.y) + ");");
    Line(Ref(base_point) + "=IFCCARTESIANPOINT((0.,0.," + L(downwards ? hi.z : lo.z) + "));");
    Line(Ref(base) + "=IFCAXIS2PLACEMENT3D(" + Ref(base_point) + ",$,$);");
    Line(Ref(solid) + "=IFCEXTRUDEDAREASOLID(" + Ref(profile) + "," + Ref(base) +
         (downwards ? ",#24," : ",#23,") + L(hi.z - lo.z) + ");");
    Line(Ref(shape) + "=IFCSHAPEREPRESENTATION(#20,'Body','SweptSolid',(" + Ref(solid) + "));");
    Line(Ref(product) + "=IFCPRODUCTDEFINITIONSHAPE($,$,(" + Ref(shape) + "));");
    Line(Ref(placement) + "=IFCLOCALPLACEMENT(#51,#21);");
    const std::string guid = "E" + std::to_string(element) + std::string(21, 'x');
    Line(Ref(element) + "=" + ifc_class + "('" + guid.substr(0, 22) + "',$,'" + name + "',$,$," +
         Ref(placement) + "," + Ref(product) + tail + ");");
    return element;
  }

  void Line(const std::string& text) { out_ << text << "\n"; }
  static std::string Ref(int id) { return "#" + std::to_string(id); }
  /// A length in the file's unit.
  std::string L(double metres) const { return N(metres * unit_); }
  static std::string N(double value) {
    std::ostringstream s;
    s.precision(17);
    s << value;
    std::string text = s.str();
    if (text.find_first_of(".eE") == std::string::npos)
      text += ".";
    return text;
  }

  IfcRoomOptions o_;
  double unit_;
  int id_ = 100;
  std::ostringstream out_;
};

inline std::string IfcRoom(const IfcRoomOptions& options = {}) {
  return IfcRoomWriter(options).Text();
}

}  // namespace mbfuse::testing
