/* Materials, lights and spectra as the kernels read them. Shared verbatim by the host
 * (C++) and the kernels (OpenCL C 1.2): plain structs of 4-byte scalars only, so both
 * compilers lay them out identically (checked by a static_assert on the host).
 *
 * Spectra: every spectrum the kernels need (reflectances, eta/k, emission, the CIE
 * observer) is resampled on the host to a uniform grid of SPECTRUM_SAMPLES values from
 * SPECTRUM_LAMBDA_MIN to SPECTRUM_LAMBDA_MAX (1 nm apart) and stored in one float table;
 * a spectrum is referred to by its index in that table (row). Lookup interpolates
 * linearly and holds the end values outside the grid. Rows 0..2 are x̄, ȳ, z̄ of CIE 1931.
 */
#ifndef STOKES_SCENE_LAYOUT_H
#define STOKES_SCENE_LAYOUT_H

#define SPECTRUM_LAMBDA_MIN 300.0f
#define SPECTRUM_LAMBDA_MAX 830.0f
#define SPECTRUM_SAMPLES 531
#define SPECTRUM_CIE_X 0
#define SPECTRUM_CIE_Y 1
#define SPECTRUM_CIE_Z 2
#define SPECTRUM_NONE (-1)

/* Material families: each has its own shade kernel (the sort stage's queues). */
#define MATERIAL_DIFFUSE 0
#define MATERIAL_CONDUCTOR 1
#define MATERIAL_DIELECTRIC 2
#define MATERIAL_EMITTER 3 /* black: absorbs everything, only emits */
/* thin two-sided sheets: the ray passes straight through, filtered */
#define MATERIAL_POLARIZER 4
#define MATERIAL_RETARDER 5
#define MATERIAL_ROTATOR 6
#define MATERIAL_FILTER 7
#define MATERIAL_IS_SHEET(t) ((t) >= MATERIAL_POLARIZER && (t) <= MATERIAL_FILTER)
/* Lambertian in both lobes with fluorescent re-radiation (kernels/fluorescence.h): the
 * elastic lobe reflects `reflectance` (the matrix's diagonal), the fluorescent lobe moves
 * energy to longer wavelengths. With fluorescence off it is shaded as MATERIAL_DIFFUSE. */
#define MATERIAL_FLUORESCENT 8
/* A dielectric coating (ior, roughness) over a Lambertian base (reflectance): the coating's
 * Fresnel reflection lobe scaled by plastic_specular, and the diffuse light that enters and
 * leaves through the coating (kernels/plastic.h). Polarising, like the dielectric. */
#define MATERIAL_PLASTIC 9

#define MATERIAL_FLAG_TWO_SIDED 1u /* emits from both faces */
#define MATERIAL_FLAG_SELLMEIER 2u /* dielectric ior from the Sellmeier coefficients */
#define MATERIAL_FLAG_ALPHA_MASK 256u /* glTF alphaMode MASK: no surface where the base colour
                                         alpha is below alpha_cutoff (kernels/texture.h) */
#define MATERIAL_FLAG_ROUGHNESS_PERCEPTUAL 4096u /* roughness_texture: alpha = roughness × G² (glTF),
                                                   else roughness × G (kernels/material_textures.h) */
#define MATERIAL_FLAG_BASE_METAL 8192u /* a conductor whose eta, k come from its base colour texture
                                          (Gulbrandsen's mapping per lane, kernels/material_textures.h) */

typedef struct {
  unsigned int type;   /* MATERIAL_* */
  unsigned int flags;  /* MATERIAL_FLAG_* */
  int reflectance;     /* spectrum row: diffuse reflectance; sheets: transmittance */
  int eta;             /* spectrum row: conductor n */
  int k;               /* spectrum row: conductor k */
  int emission;        /* spectrum row of the emitted radiance, SPECTRUM_NONE if none */
  float roughness;     /* GGX alpha; 0 = smooth (delta lobes) */
  float ior;           /* dielectric: constant interior ior (when not Sellmeier) */
  float sellmeier_b[3]; /* dielectric: n² = 1 + Σ B λ²/(λ² − C), λ in µm */
  float sellmeier_c[3];
  float filter_angle;  /* camera filters: axis angle from the image's horizontal, radians */
  int normal_texture;  /* normalTexture's DeviceTexture (level 0; texels (x, y, z, 0) in tangent
                          space, scale applied: kernels/texture.h, normal_map), -1: none */
  /* sheets */
  float axis[3];           /* polarizer transmission axis / retarder fast axis, world space */
  float extinction;        /* polarizer: open/closed intensity ratio; 0 = ideal */
  float retardance;        /* retarder: radians at retardance_lambda */
  float retardance_lambda; /* nm; 0 = the same at every wavelength, else δ(λ) = δ0 λ0 / λ */
  float rotation;          /* rotator: radians, counter-clockwise as seen toward the source */
  float pad2;
  /* fluorescent (kernels/fluorescence.h) */
  int fluo_offset;            /* its block in the fluorescence table (kernels/fluorescence.h):
                                 grids, the light-side inverse CDF, then the fluorescent part
                                 of the Donaldson matrix, row-major [emission][excitation] */
  int fluo_excitation_count;  /* grid sizes (both >= 2) */
  int fluo_emission_count;
  int fluo_lobe_elastic;      /* spectrum rows: the expected contribution of each lobe at an */
  int fluo_lobe_fluorescent;  /* emission wavelength, for the choice between the lobes */
  /* plastic (kernels/plastic.h; also ior, roughness, reflectance) */
  float plastic_specular;     /* the scale of the coating's reflection lobe, [0, 1] */
  float plastic_fdr;          /* the coating's internal diffuse reflectance Fdr */
  int plastic_albedo;         /* spectrum row: rough coatings' reflection albedo E(μ), sample
                                 i at μ = i / (SPECTRUM_SAMPLES − 1); SPECTRUM_NONE: smooth */
  /* the base colour texture (kernels/texture.h) */
  int base_texture;   /* its DeviceTexture, -1: none (the reflectance spectrum row applies) */
  float alpha_cutoff; /* MATERIAL_FLAG_ALPHA_MASK: cut out where alpha < alpha_cutoff */
  float alpha;        /* the alpha without a texture (baseColorFactor's) */
  int emission_texture; /* emissiveTexture's DeviceTexture (level 0 only; its texels' spectra
                           multiply the emission per lane, kernels/texture.h), -1: none */
  int reflectance_texture; /* STOKES_material reflectance_texture's DeviceTexture (diffuse, plastic,
                              fluorescent: its texels' spectra multiply the reflectance row's per
                              lane, the elastic one only for fluorescent; kernels/texture.h), -1: none */
  /* roughness textures (kernels/material_textures.h: material_at, in sort_queue and shade_point) */
  int roughness_texture; /* glTF metallicRoughnessTexture, STOKES_material roughness_texture: its
                            DeviceTexture (level 0; texels (B, G, 0, 0), the raw channels), -1: none */
  int metal_twin;        /* glTF metallic texture: the diffuse variant, where metallic × B < 0.5; -1: none */
  float metallic;        /* glTF metallicFactor (with metal_twin) */
  int plastic_levels;    /* plastic with a roughness texture: the albedo rows from plastic_albedo, one
                            per alpha = roughness × l / (levels − 1), then a row of their Fdr; 0: none */
} DeviceMaterial; /* 41 × 4 bytes */

#define LIGHT_TRIANGLE 0    /* an emissive triangle: radiance from its material */
#define LIGHT_POINT 1       /* intensity W·sr⁻¹·nm⁻¹ */
#define LIGHT_SPOT 2        /* point with a cone (glTF KHR_lights_punctual falloff) */
#define LIGHT_DIRECTIONAL 3 /* irradiance W·m⁻²·nm⁻¹ from direction -dir */
#define LIGHT_ENVIRONMENT 4 /* constant radiance from every direction */
#define LIGHT_ENVIRONMENT_IMAGE 5 /* an equirectangular image (kernels/environment.h): its block
                                     in the spectrum table starts at row `prim` */
#define LIGHT_ENVIRONMENT_SKY 6   /* the polarised Rayleigh sky: a block as an image's, without pixels */
#define LIGHT_SUN 7               /* the sky's sun: a distant disc toward dir, cos_outer its radius */

typedef struct {
  unsigned int type;  /* LIGHT_* */
  int spectrum;       /* spectrum row of its emission */
  int prim;           /* LIGHT_TRIANGLE: the triangle */
  unsigned int flags; /* MATERIAL_FLAG_TWO_SIDED for triangles */
  float pos[3];       /* point/spot position */
  float area;         /* LIGHT_TRIANGLE: area */
  float dir[3];       /* spot/directional: direction the light travels (unit); LIGHT_TRIANGLE: the
                         triangle's unit normal, (p1 − p0) × (p2 − p0) normalised */
  float cos_inner;    /* spot: cosines of the cone half-angles */
  float cos_outer;
  float pmf;          /* probability of choosing it (∝ power) */
  float cdf;          /* Σ pmf of the lights before it */
  int texture;        /* LIGHT_TRIANGLE: its material's emission_texture, -1: none */
} DeviceLight; /* 16 × 4 bytes */

/* A texture as a material reads it (kernels/texture.h): a block of width × height texels of
 * the texel table, row-major from the image's top row, each float4 (c0, c1, c2, alpha) with
 * (c0, c1, c2) the sigmoid-polynomial uplift (kernels/rgb_spectrum.h, scale 1) of the
 * texel's linear-sRGB colour times the material's baseColorFactor. */
#define TEXTURE_WRAP_REPEAT 0
#define TEXTURE_WRAP_CLAMP 1  /* CLAMP_TO_EDGE */
#define TEXTURE_WRAP_MIRROR 2 /* MIRRORED_REPEAT */
#define TEXTURE_FLAG_NEAREST 1u /* magnification NEAREST; else bilinear */

typedef struct {
  int offset;            /* its first texel in the texel table */
  int width, height;
  int texcoord;          /* 0: TEXCOORD_0, 1: TEXCOORD_1 */
  unsigned int wrap_s, wrap_t; /* TEXTURE_WRAP_* */
  unsigned int flags;    /* TEXTURE_FLAG_* */
  float pad;
  float transform[6];    /* uv' = (t0 u + t1 v + t2, t3 u + t4 v + t5): KHR_texture_transform */
  float pad2[2];
} DeviceTexture; /* 16 × 4 bytes */

/* The scene as every wavefront kernel receives it (path_args.h), declared once for the
 * host (host/render/scene_buffers.h holds a member of each name) and the kernels:
 *   X(name, OpenCL C parameter declaration)
 *   bvh_nodes, bvh_packs  the 8-wide BVH (shared/bvh_layout.h)
 *   positions, normals    float4 per vertex (w = 1, resp. 0); texcoords float2 per vertex
 *   texcoords1            TEXCOORD_1, float2 per vertex (one entry when the scene has none)
 *   tangents              float4 per vertex (xyz, w the bitangent's sign) for normal maps (one
 *                         entry when no material has one)
 *   vertex_colors, vertex_colored  COLOR_0: float4 (c0, c1, c2, 0) per vertex, the sigmoid-
 *                         polynomial uplift of its linear-sRGB colour (kernels/texture.h:
 *                         vertex_colour); one entry and vertex_colored 0 when the scene has none
 *   textures, texels      DeviceTexture per (texture, material factor); the texel table
 *   alpha_masked          how many materials are MATERIAL_FLAG_ALPHA_MASK (0: traversal never
 *                         looks at a hit's material)
 *   triangles             v0, v1, v2, material
 *   materials, spectra    DeviceMaterial table; the spectrum table (SPECTRUM_SAMPLES per row;
 *                         an image environment's block takes whole rows of it, environment.h)
 *   lights, light_count   DeviceLight table (pmf ∝ power)
 *   prim_light            per triangle: its light, or -1
 *   environment_light     the environment's light index, or -1
 *   camera_filters, camera_filter_count  filters in front of the sensor (sheet materials,
 *                         from the scene toward the sensor)
 *   fluorescence_table    the fluorescent materials' blocks (kernels/fluorescence.h) */
#define STOKES_SCENE_FIELDS(X)                          \
  X(bvh_nodes, global const float*)                     \
  X(bvh_packs, global const float*)                     \
  X(positions, global const float4*)                    \
  X(normals, global const float4*)                      \
  X(texcoords, global const float2*)                    \
  X(texcoords1, global const float2*)                   \
  X(tangents, global const float4*)                     \
  X(vertex_colors, global const float4*)                \
  X(vertex_colored, uint)                               \
  X(textures, global const DeviceTexture*)              \
  X(texels, global const float4*)                       \
  X(alpha_masked, uint)                                 \
  X(triangles, global const uint4*)                     \
  X(materials, global const DeviceMaterial*)            \
  X(spectra, global const float*)                       \
  X(lights, global const DeviceLight*)                  \
  X(light_count, uint)                                  \
  X(prim_light, global const int*)                      \
  X(environment_light, int)                             \
  X(camera_filters, global const DeviceMaterial*)       \
  X(camera_filter_count, uint)                          \
  X(fluorescence_table, global const float*)

#endif
