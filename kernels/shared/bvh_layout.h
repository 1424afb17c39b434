/* The BVH as the kernels read it. Shared verbatim by the host (C++) and the kernels
 * (OpenCL C 1.2): only plain macros and integer arithmetic here.
 *
 * Nodes: an 8-wide BVH ("BVH8"). Node i occupies BVH_NODE_FLOATS consecutive floats of
 * the node buffer, starting at i * BVH_NODE_FLOATS. Its 8 child boxes are stored
 * structure-of-arrays so one vload8 fetches one plane of all 8 children:
 *
 *   offset  0..7   lo.x of children 0..7        offset 24..31  hi.y
 *   offset  8..15  hi.x                         offset 32..39  lo.z
 *   offset 16..23  lo.y                         offset 40..47  hi.z
 *   offset 48..55  child references (int32 bit patterns, as_int8 of the floats)
 *   offset 56..63  unused (keeps a node at 256 bytes, 4 cache lines)
 *
 * Child reference c (int32):
 *   c >= 0            an interior node: its index
 *   c <  0            a leaf: ~c = (first_pack << BVH_LEAF_COUNT_BITS) | (pack_count - 1)
 * An unused slot has an empty box (lo = +inf, hi = -inf); the traversal's ordered slab test
 * (near plane chosen by the ray's direction sign) never reports it as hit, whatever c is.
 * The root is node 0. A scene with no triangles has one node with 8 empty slots.
 *
 * Triangles: leaves point at "packs" of BVH_PACK_WIDTH triangles, also SoA, so a leaf is
 * intersected 4 triangles at a time with float4 arithmetic (Möller–Trumbore):
 *
 *   offset  0..3 v0.x  4..7 v0.y  8..11 v0.z      (first vertex)
 *   offset 12..15 e1.x 16..19 e1.y 20..23 e1.z    (v1 - v0)
 *   offset 24..27 e2.x 28..31 e2.y 32..35 e2.z    (v2 - v0)
 *   offset 36..39 triangle index (int32 bit patterns) into the scene's triangle list, -1 unused
 * Unused lanes have zero edges (determinant 0: never hit).
 */
#ifndef STOKES_BVH_LAYOUT_H
#define STOKES_BVH_LAYOUT_H

#define BVH_WIDTH 8
#define BVH_NODE_FLOATS 64
#define BVH_OFF_LO_X 0
#define BVH_OFF_HI_X 8
#define BVH_OFF_LO_Y 16
#define BVH_OFF_HI_Y 24
#define BVH_OFF_LO_Z 32
#define BVH_OFF_HI_Z 40
#define BVH_OFF_CHILD 48

#define BVH_LEAF_COUNT_BITS 2 /* a leaf holds 1..4 packs (up to 16 triangles) */
#define BVH_LEAF_MAX_PACKS (1 << BVH_LEAF_COUNT_BITS)

#define BVH_PACK_WIDTH 4
#define BVH_PACK_FLOATS 40
#define BVH_PACK_OFF_V0 0
#define BVH_PACK_OFF_E1 12
#define BVH_PACK_OFF_E2 24
#define BVH_PACK_OFF_PRIM 36

/* Traversal stack entries per ray at least; the host computes what each BVH needs and
 * passes it as the kernel option BVH_STACK_SIZE (kernels/config.h). */
#define BVH_MIN_STACK_SIZE 64

#endif
