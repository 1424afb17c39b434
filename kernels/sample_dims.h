/* The sample dimensions of a path, named (rng.h: sample_uniform draws dimension `dim` of
 * the pixel sample's stream). The camera stage uses 0 .. DIM_CAMERA_COUNT − 1; the vertex at depth d uses
 * the block DIM_VERTEX(d, which) = DIM_CAMERA_COUNT + DIMS_PER_VERTEX d + which. */
#ifndef STOKES_SAMPLE_DIMS_H
#define STOKES_SAMPLE_DIMS_H

enum {
  DIM_PIXEL_X = 0,    /* generate: position within the pixel (a pair) */
  DIM_PIXEL_Y = 1,
  DIM_LAMBDA = 2,     /* generate: the wavelength batch's stratified offset */
  DIM_LENS_U = 4,     /* generate: the point on a thin lens's aperture (a pair; drawn only when
                         the camera has an aperture) */
  DIM_LENS_V = 5,
  DIM_CAMERA_COUNT = 8
};

/* The sampler (rng.h) stratifies dimensions 2k and 2k + 1 jointly: two-dimensional samples
 * take such a pair, one-dimensional ones the first of a pair of their own. */
enum {
  DIM_LIGHT_U = 0,      /* next-event estimation: the point on the light (a pair) */
  DIM_LIGHT_V = 1,
  DIM_BSDF_U = 2,       /* BSDF sampling: the direction or microfacet normal (a pair) */
  DIM_BSDF_V = 3,
  DIM_LIGHT_CHOICE = 4, /* next-event estimation: which light */
  DIM_BSDF_LOBE = 6,    /* dielectric: reflection or refraction */
  DIM_BSDF_LANE = 8,    /* dielectric, dispersive: the wavelength kept */
  DIM_ROULETTE = 10,    /* Russian roulette */
  DIM_FLUO_LOBE = 12,   /* fluorescent vertex: elastic or fluorescent lobe */
  DIM_FLUO_BATCH = 14,  /* fluorescent vertex: the light-side batch's offset */
  DIMS_PER_VERTEX = 16
};

#define DIM_VERTEX(depth, which) ((uint)DIM_CAMERA_COUNT + (uint)DIMS_PER_VERTEX * (depth) + (uint)(which))

#endif
