#pragma once
// The scene on the device: the BVH (nodes + triangle packs) for traversal, the indexed
// mesh for shading, and the material/light/spectrum tables of scene_tables.h.
#include <CL/opencl.hpp>

#include "bvh/bvh.h"
#include "device/device.h"
#include "render/scene_tables.h"
#include "scene/scene.h"

namespace stokes {

struct SceneBuffers {
  cl::Buffer bvh_nodes;   // float, BVH_NODE_FLOATS per node
  cl::Buffer bvh_packs;   // float, BVH_PACK_FLOATS per pack
  cl::Buffer positions;   // float4 per vertex (w = 1)
  cl::Buffer normals;     // float4 per vertex (w = 0)
  cl::Buffer texcoords;   // float2 per vertex
  cl::Buffer triangles;   // uint4 per triangle: v0, v1, v2, material
  cl::Buffer materials;   // DeviceMaterial
  cl::Buffer spectra;     // float, SPECTRUM_SAMPLES per row
  cl::Buffer lights;      // DeviceLight
  cl::Buffer prim_light;  // int per triangle
  cl::Buffer camera_filters;  // DeviceMaterial per camera filter
  cl::Buffer fluorescence;    // float: the fluorescent materials' matrix blocks
  size_t triangle_count = 0;
  int stack_size = 0;     // the BVH's traversal stack need (-D BVH_STACK_SIZE)
  SceneTables tables;     // the host copy of what was uploaded

  // Sets the SCENE_PARAMS arguments (kernels/path_args.h) from `index` on; returns the
  // index after them.
  int set_args(cl::Kernel& k, int index) const;
};

SceneBuffers upload_scene(ComputeDevice& device, const Scene& scene, const Bvh& bvh);

}  // namespace stokes
