/* The sample dimensions of a path, named (rng.h draws dimension `dim` of the path's
 * stream). The camera stage uses 0 .. DIM_CAMERA_COUNT − 1; the vertex at depth d uses
 * the block DIM_VERTEX(d, which) = DIM_CAMERA_COUNT + DIMS_PER_VERTEX d + which. */
#ifndef STOKES_SAMPLE_DIMS_H
#define STOKES_SAMPLE_DIMS_H

enum {
  DIM_PIXEL_X = 0,    /* generate: position within the pixel */
  DIM_PIXEL_Y = 1,
  DIM_LAMBDA = 2,     /* generate: the wavelength batch's stratified offset */
  DIM_CAMERA_COUNT = 8
};

enum {
  DIM_LIGHT_CHOICE = 0, /* next-event estimation: which light */
  DIM_LIGHT_U = 1,      /* ... and the point on it */
  DIM_LIGHT_V = 2,
  DIM_BSDF_U = 3,       /* BSDF sampling: the direction (or microfacet normal) */
  DIM_BSDF_V = 4,
  DIM_BSDF_LOBE = 5,    /* dielectric: reflection or refraction */
  DIM_BSDF_LANE = 6,    /* dielectric, dispersive: the wavelength kept */
  DIM_ROULETTE = 7,     /* Russian roulette */
  DIM_FLUO_LOBE = 8,    /* fluorescent vertex: elastic or fluorescent lobe */
  DIM_FLUO_BATCH = 9,   /* fluorescent vertex: the light-side batch's offset */
  DIMS_PER_VERTEX = 16
};

#define DIM_VERTEX(depth, which) ((uint)DIM_CAMERA_COUNT + (uint)DIMS_PER_VERTEX * (depth) + (uint)(which))

#endif
