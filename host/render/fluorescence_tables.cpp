#include "render/fluorescence_tables.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace stokes {
namespace {

constexpr int kCells = SPECTRUM_SAMPLES - 1;
constexpr double kSensorLo = 360.0, kSensorHi = 830.0;

double cell_centre(int k) { return SPECTRUM_LAMBDA_MIN + k + 0.5; }

int add_row(std::vector<float>& spectra, const std::vector<double>& values) {
  const int row = (int)(spectra.size() / SPECTRUM_SAMPLES);
  for (int i = 0; i < SPECTRUM_SAMPLES; ++i) spectra.push_back((float)values[i]);
  return row;
}

}  // namespace

void add_fluorescent_material(const ReradiationMatrix& m, const CellSpectrum& lights, DeviceMaterial& d,
                              std::vector<float>& table, std::vector<float>& spectra) {
  const size_t nx = m.excitation_nm.size(), no = m.emission_nm.size();
  if (nx < 2 || no < 2)
    throw InputError(m.source + ": a fluorescent material needs at least 2 excitation and 2 emission wavelengths");
  const double step = m.step_nm();
  d.fluo_offset = (int)table.size();
  d.fluo_excitation_count = (int)nx;
  d.fluo_emission_count = (int)no;
  table.push_back((float)m.excitation_nm.front());
  table.push_back((float)m.emission_nm.front());
  table.push_back((float)step);
  table.push_back((float)kInverseCdfPoints);
  const size_t q_at = table.size();
  table.resize(q_at + kInverseCdfPoints + 1);  // Q, filled below
  for (size_t o = 0; o < no; ++o)
    for (size_t i = 0; i < nx; ++i)
      table.push_back(m.emission_nm[o] > m.excitation_nm[i] + 1e-6 ? (float)m.at(o, i) : 0.0f);

  // F on the cells, once: F[x][e] = F(centre x → centre e)
  std::vector<double> F((size_t)kCells * kCells);
  for (int x = 0; x < kCells; ++x)
    for (int e = x + 1; e < kCells; ++e) F[(size_t)x * kCells + e] = m.fluorescence(cell_centre(x), cell_centre(e));

  // light-side density
  std::vector<double> visible(kCells, 0.0), any(kCells, 0.0);
  for (int x = 0; x < kCells; ++x) {
    for (int e = 0; e < kCells; ++e) {
      const double f = F[(size_t)x * kCells + e];
      any[x] += f;
      if (cell_centre(e) >= kSensorLo && cell_centre(e) <= kSensorHi) visible[x] += f;
    }
    // support: a cell whose centre misses the re-emitting range but whose edges reach it
    const double lo = SPECTRUM_LAMBDA_MIN + x, hi = lo + 1.0;
    if (any[x] == 0.0 && (m.fluorescent_energy(lo) > 0.0 || m.fluorescent_energy(hi) > 0.0))
      any[x] = 1e-3 * std::max(m.fluorescent_energy(lo), m.fluorescent_energy(hi));
    visible[x] *= lights.empty() ? 0.0 : lights[x];
  }
  double sv = 0.0, sa = 0.0;
  for (int x = 0; x < kCells; ++x) {
    sv += visible[x];
    sa += any[x];
  }
  std::vector<double> p(kCells);
  for (int x = 0; x < kCells; ++x) {
    if (sa <= 0.0) p[x] = 1.0 / kCells;
    else if (sv <= 0.0) p[x] = any[x] / sa;
    else p[x] = 0.8 * visible[x] / sv + 0.2 * any[x] / sa;
  }
  std::vector<double> cdf(SPECTRUM_SAMPLES, 0.0);
  for (int x = 0; x < kCells; ++x) cdf[x + 1] = cdf[x] + p[x];
  for (double& c : cdf) c /= cdf.back();
  cdf.back() = 1.0;
  // the inverse CDF at u = m / M (the CDF is linear on each cell), strictly increasing in
  // float so that every u cell has a finite density
  const int M = kInverseCdfPoints;
  int k = 0;
  float prev = -1.0f;
  for (int q = 0; q <= M; ++q) {
    const double u = (double)q / M;
    while (k < kCells - 1 && cdf[k + 1] < u) ++k;
    while (k < kCells - 1 && cdf[k + 1] <= cdf[k]) ++k;  // skip empty cells
    const double width = cdf[k + 1] - cdf[k];
    const double t = width > 0.0 ? std::clamp((u - cdf[k]) / width, 0.0, 1.0) : 0.0;
    float lambda = (float)(SPECTRUM_LAMBDA_MIN + k + t);
    if (q > 0 && !(lambda > prev + 1e-3f)) lambda = prev + 1e-3f;
    table[q_at + q] = prev = lambda;
  }

  // lobe spectra, at the table's sample wavelengths
  const Spectrum r = m.reflectance();
  std::vector<double> elastic(SPECTRUM_SAMPLES), fluorescent(SPECTRUM_SAMPLES);
  auto light_at = [&](double lambda) {
    if (lights.empty()) return 0.05;
    const int k = std::clamp((int)std::floor(lambda - SPECTRUM_LAMBDA_MIN), 0, kCells - 1);
    return lights[k] + 0.05;
  };
  for (int s = 0; s < SPECTRUM_SAMPLES; ++s) {
    const double lambda = SPECTRUM_LAMBDA_MIN + s;
    elastic[s] = r(lambda) * light_at(lambda);
    double sum = 0.0;
    for (int x = 0; x < kCells && cell_centre(x) < lambda; ++x)
      sum += m.fluorescence(cell_centre(x), lambda) * light_at(cell_centre(x));
    fluorescent[s] = sum;
  }
  d.fluo_lobe_elastic = add_row(spectra, elastic);
  d.fluo_lobe_fluorescent = add_row(spectra, fluorescent);
}

}  // namespace stokes
