#pragma once
// The scene on the device: the BVH (nodes + triangle packs) for traversal, the indexed
// mesh for shading, and the material/light/spectrum tables of scene_tables.h.
#include <CL/opencl.hpp>

#include "bvh/bvh.h"
#include "device/device.h"
#include "render/scene_tables.h"
#include "scene/scene.h"

namespace stokes {

// One member per line of STOKES_SCENE_FIELDS (kernels/shared/scene_layout.h), bound to
// every wavefront kernel by wavefront_args.h in that order.
struct SceneBuffers {
  cl::Buffer bvh_nodes;   // float, BVH_NODE_FLOATS per node
  cl::Buffer bvh_packs;   // float, BVH_PACK_FLOATS per pack
  cl::Buffer positions;   // float4 per vertex (w = 1)
  cl::Buffer normals;     // float4 per vertex (w = 0)
  cl::Buffer texcoords;   // float2 per vertex
  cl::Buffer texcoords1;  // float2 per vertex (TEXCOORD_1), one when the scene has none
  cl::Buffer tangents;  // float4 per vertex (texture_tables.h), one when no material has a normal map
  cl::Buffer vertex_colors;  // float4 per vertex (COLOR_0's uplift, texture_tables.h), one when none
  cl_uint vertex_colored = 0;  // 1: the scene has COLOR_0
  cl::Buffer textures;    // DeviceTexture per (texture, material factor)
  cl::Buffer texels;      // float4 per texel (render/texture_tables.h)
  cl_uint alpha_masked = 0;  // alpha-masked materials (0: traversal ignores materials)
  cl::Buffer triangles;   // uint4 per triangle: v0, v1, v2, material
  cl::Buffer materials;   // DeviceMaterial
  cl::Buffer spectra;     // float, SPECTRUM_SAMPLES per row
  cl::Buffer lights;      // DeviceLight
  cl_uint light_count = 0;
  cl::Buffer prim_light;  // int per triangle
  cl_int environment_light = -1;
  cl::Buffer camera_filters;  // DeviceMaterial per camera filter
  cl_uint camera_filter_count = 0;
  cl::Buffer fluorescence_table;  // float: the fluorescent materials' matrix blocks

  size_t triangle_count = 0;
  int stack_size = 0;     // the BVH's traversal stack need (kernel option BVH_STACK_SIZE)
  SceneTables tables;     // the host copy of what was uploaded
};

SceneBuffers upload_scene(ComputeDevice& device, const Scene& scene, const Bvh& bvh);

}  // namespace stokes
