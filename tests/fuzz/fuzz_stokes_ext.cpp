// Fuzz target: the STOKES_* extensions (host/scene/stokes_material.cpp). The input is JSON
// text spliced into a fixed, valid one-triangle scene, so nearly every execution reaches
// the extension parsers instead of stopping in glTF syntax:
//   first byte % 3 == 0  "materials"[0].extensions.STOKES_material = <rest>
//                  == 1  root extensions.STOKES_environment        = <rest>
//                  == 2  "cameras"[0].extensions.STOKES_camera      = <rest>
// Files named by the input ({"file": ...}, "donaldson") are resolved next to the scene, in
// this process's scratch directory, where LLVMFuzzerInitialize puts s.csv, d.csv and d.bfc
// (fuzz_support.h: write_aux_files).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "scene/gltf_loader.h"

namespace {

const char kHead[] = R"({"asset": {"version": "2.0"},
"extensionsUsed": ["STOKES_material", "STOKES_environment", "STOKES_camera"],
"scene": 0, "scenes": [{"nodes": [0, 1]}],
"nodes": [{"name": "cam", "camera": 0, "translation": [0, 0, 3]}, {"name": "tri", "mesh": 0}],
"meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
"accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
               "min": [0, 0, 0], "max": [1, 1, 0]}],
"bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
"buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
)";

std::string scene_for(std::string_view input) {
  const int slot = input.empty() ? 0 : static_cast<unsigned char>(input[0]) % 3;
  std::string_view ext = input.empty() ? std::string_view("{}") : input.substr(1);
  std::string s = kHead;
  const std::string default_material = R"({"type": "diffuse", "reflectance": 0.5})";
  s += R"("materials": [{"name": "m", "extensions": {"STOKES_material": )";
  s += slot == 0 ? std::string(ext) : default_material;
  s += "}}],\n";
  s += R"("cameras": [{"name": "c", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.01})";
  if (slot == 2) {
    s += R"(, "extensions": {"STOKES_camera": )";
    s += ext;
    s += "}";
  }
  s += "}]";
  if (slot == 1) {
    s += R"(, "extensions": {"STOKES_environment": )";
    s += ext;
    s += "}";
  }
  s += "}\n";
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  stokes::fuzz::write_aux_files();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  auto path = stokes::fuzz::write_input("scene.gltf", scene_for(input));
  stokes::fuzz::expect_only_stokes_errors("load_gltf (STOKES_* extension)",
                                          [&] { stokes::load_gltf(path); });
  return 0;
}
