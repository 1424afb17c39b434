#include "render/scene_buffers.h"

namespace stokes {

SceneBuffers upload_scene(ComputeDevice& device, const Scene& scene, const Bvh& bvh) {
  SceneBuffers b;
  b.bvh_nodes = device.upload(bvh.nodes, "the BVH nodes");
  b.bvh_packs = device.upload(bvh.packs, "the BVH triangle packs");
  std::vector<cl_float4> pos(scene.positions.size()), nrm(scene.positions.size());
  std::vector<cl_float2> uv(scene.positions.size());
  for (size_t i = 0; i < scene.positions.size(); ++i) {
    const glm::vec3& p = scene.positions[i];
    pos[i] = {{p.x, p.y, p.z, 1.0f}};
    const glm::vec3 n = i < scene.normals.size() ? scene.normals[i] : glm::vec3(0.0f);
    nrm[i] = {{n.x, n.y, n.z, 0.0f}};
    const glm::vec2 t = i < scene.texcoords.size() ? scene.texcoords[i] : glm::vec2(0.0f);
    uv[i] = {{t.x, t.y}};
  }
  std::vector<cl_uint4> tri(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    tri[i] = {{t.v[0], t.v[1], t.v[2], t.material}};
  }
  b.positions = device.upload(pos, "the vertex positions");
  b.normals = device.upload(nrm, "the vertex normals");
  b.texcoords = device.upload(uv, "the texture coordinates");
  b.triangles = device.upload(tri, "the triangles");
  std::vector<cl_float2> uv1(scene.texcoords1.empty() ? 1 : scene.positions.size(), cl_float2{{0.0f, 0.0f}});
  for (size_t i = 0; i < scene.texcoords1.size() && i < uv1.size(); ++i) uv1[i] = {{scene.texcoords1[i].x, scene.texcoords1[i].y}};
  b.texcoords1 = device.upload(uv1, "the texture coordinates (TEXCOORD_1)");
  b.triangle_count = scene.triangles.size();
  b.stack_size = bvh.stats.stack_size;
  b.tables = build_scene_tables(scene);
  b.materials = device.upload(b.tables.materials, "the materials");
  b.spectra = device.upload(b.tables.spectra, "the spectrum table");
  b.lights = device.upload(b.tables.lights, "the lights");
  b.prim_light = device.upload(b.tables.prim_light, "the emitter map");
  b.camera_filters = device.upload(b.tables.camera_filters, "the camera filters");
  b.fluorescence_table = device.upload(b.tables.fluorescence, "the fluorescence matrices");
  b.textures = device.upload(b.tables.textures.records, "the texture records");
  b.texels = device.upload(b.tables.textures.texels, "the texel table");
  const std::vector<float>& tg = b.tables.textures.tangents;
  std::vector<cl_float4> tangents(tg.empty() ? 1 : tg.size() / 4, cl_float4{{1.0f, 0.0f, 0.0f, 1.0f}});
  for (size_t i = 0; i < tg.size() / 4; ++i) tangents[i] = {{tg[i * 4], tg[i * 4 + 1], tg[i * 4 + 2], tg[i * 4 + 3]}};
  b.tangents = device.upload(tangents, "the tangents");
  const std::vector<float>& vc = b.tables.textures.vertex_colors;
  b.vertex_colored = vc.empty() ? 0u : 1u;
  std::vector<cl_float4> colors(vc.empty() ? 1 : vc.size() / 4, cl_float4{{0.0f, 0.0f, 0.0f, 0.0f}});
  for (size_t i = 0; i < vc.size() / 4; ++i) colors[i] = {{vc[i * 4], vc[i * 4 + 1], vc[i * 4 + 2], 0.0f}};
  b.vertex_colors = device.upload(colors, "the vertex colours (COLOR_0)");
  b.alpha_masked = (cl_uint)b.tables.alpha_masked;
  b.light_count = (cl_uint)b.tables.lights.size();
  b.environment_light = (cl_int)b.tables.environment_light;
  b.camera_filter_count = (cl_uint)b.tables.camera_filters.size();
  return b;
}

}  // namespace stokes
