#pragma once
// The fluorescent materials' share of the scene tables (kernels/fluorescence.h reads them):
// each material's fluorescent matrix block in the fluorescence table, the CDF its
// light-side wavelengths are sampled from, and the two spectra the lobe choice uses.
#include <vector>

#include "kernels/shared/scene_layout.h"
#include "spectra/reradiation.h"

namespace stokes {

// Relative spectral power of all the scene's lights together, per 1 nm cell of the
// spectrum table (cell k = [300 + k, 301 + k] nm, SPECTRUM_SAMPLES − 1 cells), peak 1;
// all zero for a scene without lights.
using CellSpectrum = std::vector<double>;

constexpr int kInverseCdfPoints = 256;  // M

// Fills the fluorescence fields of `d` and appends what they refer to: the block to
// `table` (layout in kernels/fluorescence.h: ex_lo, em_lo, step, M, the inverse CDF
// Q_0..Q_M of the light-side density, then the fluorescent part of the matrix, row-major
// [emission][excitation], diagonal and anti-Stokes entries 0) and two rows to `spectra`.
//
// The light-side density is designed constant on each 1 nm cell,
//   p_x ∝ 0.8 · ê_sensor(λ') · S(λ') / norm + 0.2 · ê(λ') / norm'
// with ê(λ') = ∫ F(λ' → λ) dλ (all the material re-emits), ê_sensor the same over the
// sensor's range 360–830 nm and S = `lights`: the first part follows what direct light makes
// visible, the second (defensive) part is positive wherever the material re-emits at all,
// so no light-side wavelength that can matter has zero density. (With no light overlap the
// second part alone is used; a matrix without fluorescence gets a uniform density.) The
// kernels sample the piecewise-linear interpolation of its inverse CDF at kInverseCdfPoints,
// whose density they compute exactly from Q.
// The lobe spectra, at emission wavelength λ, with S' = S + 0.05 (light may arrive with any
// spectrum after other interactions):
//   elastic(λ) = r(λ) S'(λ),   fluorescent(λ) = ∫ F(λ' → λ) S'(λ') dλ'.
void add_fluorescent_material(const ReradiationMatrix& m, const CellSpectrum& lights, DeviceMaterial& d,
                              std::vector<float>& table, std::vector<float>& spectra);

}  // namespace stokes
