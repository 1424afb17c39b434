#pragma once
// The glTF documents the texture and tangent tests write by hand (they need attributes,
// images and extensions the Scene builder does not make): one binary buffer, scene.bin,
// whose accessors are appended 4-byte aligned, the nodes and scene roots, and the file pair
// written at the end. The caller fills the rest of the document (cameras, materials,
// images, extensions).
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

namespace stokes::test {

struct GltfWriter {
  using json = nlohmann::json;
  std::vector<unsigned char> bin;
  json accessors = json::array(), views = json::array(), meshes = json::array(), nodes = json::array(),
       roots = json::array();

  // An accessor of `count` elements (glTF `type`, `component` type) over the n bytes at p,
  // which go to the end of the buffer in a view of their own; returns its index.
  int add(const void* p, size_t n, size_t count, const char* type, int component) {
    const size_t at = bin.size();
    bin.resize(at + n);
    std::memcpy(bin.data() + at, p, n);
    while (bin.size() % 4) bin.push_back(0);
    views.push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", n}});
    accessors.push_back({{"bufferView", views.size() - 1}, {"componentType", component}, {"count", count}, {"type", type}});
    return int(accessors.size() - 1);
  }

  // A node that is a root of the scene; returns its index.
  size_t add_root(const json& node) {
    nodes.push_back(node);
    roots.push_back(nodes.size() - 1);
    return nodes.size() - 1;
  }

  // dir/scene.gltf (doc with the nodes, the one scene, the meshes, accessors, views and
  // buffer set) and dir/scene.bin; returns the .gltf's path.
  std::filesystem::path write(const std::filesystem::path& dir, json doc) const {
    doc["nodes"] = nodes;
    doc["scenes"] = json::array({{{"nodes", roots}}});
    doc["scene"] = 0;
    doc["meshes"] = meshes;
    doc["accessors"] = accessors;
    doc["bufferViews"] = views;
    doc["buffers"] = json::array({{{"uri", "scene.bin"}, {"byteLength", bin.size()}}});
    std::ofstream(dir / "scene.bin", std::ios::binary).write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
    std::ofstream(dir / "scene.gltf") << doc.dump(1);
    return dir / "scene.gltf";
  }
};

}  // namespace stokes::test
