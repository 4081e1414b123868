# Building models from other formats than ViSP's: IFC2X3 and IFC4 through IFC++, glTF 2.0 through
# assimp, OBJ and PLY through geometry's reader; each into the tracker's polygon model and the
# renderer's labelled mesh (README, "Dependencies", says why these two libraries).
find_package(IfcPlusPlus REQUIRED)
find_package(assimp 5 REQUIRED)
mbfuse_add_library(model_import src/import_building.cc src/ifc_mesh.cc src/scene_mesh.cc)
target_link_libraries(mbfuse_model_import PUBLIC mbfuse::model mbfuse::geometry
  PRIVATE IfcPlusPlus::IfcPlusPlus assimp::assimp nlohmann_json::nlohmann_json)
