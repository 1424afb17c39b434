// The device tables built from a scene (host/render/scene_tables.h): what they say about
// what they leave out.
#include <gtest/gtest.h>

#include <string>

#include "render/scene_tables.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

using namespace test;

std::string texture_warning(const SceneTables& t) {
  for (const std::string& w : t.warnings)
    if (w.find("base colour textures") != std::string::npos) return w;
  return "";
}

Material textured(const std::string& name, MaterialType type = MaterialType::kDiffuse) {
  Material m = diffuse(0.5);
  m.name = name;
  m.type = type;
  m.base_color_texture = 0;
  return m;
}

// Base colour textures are rendered on diffuse materials (no warning); on the others the
// warning names every material whose texture is not rendered, with its type (the first
// five, then how many more).
TEST(SceneTables, TextureWarningNamesTheMaterials) {
  Scene s;
  s.textures.resize(1);
  s.textures[0].width = s.textures[0].height = 1;
  s.textures[0].rgba = {0.5f, 0.25f, 0.125f, 1.0f};
  add_quad(s, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, add_material(s, diffuse(0.5)));
  EXPECT_EQ(texture_warning(build_scene_tables(s)), "");
  add_quad(s, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, add_material(s, textured("crate")));
  EXPECT_EQ(texture_warning(build_scene_tables(s)), "");
  EXPECT_EQ(build_scene_tables(s).textures.records.size(), 1u);
  add_quad(s, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, add_material(s, textured("brass", MaterialType::kConductor)));
  EXPECT_EQ(texture_warning(build_scene_tables(s)),
            "base colour textures are rendered on diffuse materials and glTF metals only: material 'brass' (conductor) uses its "
            "baseColorFactor only");
  for (const char* n : {"a", "b", "c", "d", "e", "f"})
    add_quad(s, {0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}, add_material(s, textured(n, MaterialType::kConductor)));
  EXPECT_EQ(texture_warning(build_scene_tables(s)),
            "base colour textures are rendered on diffuse materials and glTF metals only: materials 'brass' (conductor), 'a' "
            "(conductor), 'b' (conductor), 'c' (conductor), 'd' (conductor) and 2 more use their baseColorFactor only");
}

}  // namespace
}  // namespace stokes
