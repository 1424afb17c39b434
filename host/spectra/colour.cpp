// Colorimetry and the RGB -> spectrum uplift.
//
// Integration rule: every XYZ here is a sum over whole nanometres 360, 361, ..., 830 of
// S(λ)·x̄(λ) (Δλ = 1 nm), the rule of the CIE tables and of pbrt-v4 (CIE_Y_integral).
//
// The uplift fits Jakob & Hanika, "A Low-Dimensional Function Space for Efficient
// Spectral Upsampling" (Eurographics 2019): s(λ) = S(c0 λ² + c1 λ + c2),
// S(x) = ½ + x / (2√(1 + x²)). The fit works on a normalised wavelength
// t = (λ − 360)/(830 − 360) ∈ [0, 1] for conditioning, minimises the CIELAB difference
// (D65 white) between the spectrum under D65 and the target colour with damped
// Gauss–Newton (Levenberg–Marquardt), and walks from a grey towards saturated targets
// (continuation), as the paper does when it fills its table. The coefficients are
// converted to the nanometre form at the end.
#include "spectra/colour.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "common/error.h"
#include "common/paths.h"

namespace stokes {

namespace {

constexpr int kLambdaMin = 360;
constexpr int kLambdaMax = 830;
constexpr int kSamples = kLambdaMax - kLambdaMin + 1;  // 471

using Mat3 = std::array<Vec3d, 3>;  // rows

Vec3d mul(const Mat3& m, const Vec3d& v) {
  return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
          m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
          m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

double det(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Inverse by cofactors; the caller makes sure the matrix is not singular.
Mat3 inverse(const Mat3& m) {
  const double d = 1.0 / det(m);
  Mat3 r;
  r[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * d;
  r[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * d;
  r[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * d;
  r[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * d;
  r[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * d;
  r[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * d;
  r[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * d;
  r[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * d;
  r[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * d;
  return r;
}

// sRGB / Rec. 709 (IEC 61966-2-1): primaries R (0.64, 0.33), G (0.30, 0.60),
// B (0.15, 0.06), white D65 (0.3127, 0.3290), Y_white = 1. The matrix is derived from
// the chromaticities in double precision (it agrees with the 4-decimal matrix printed in
// the standard, 0.4124 0.3576 0.1805 / ..., to the printed digits) so that the two
// directions are exact inverses.
struct SrgbMatrices {
  Mat3 to_xyz, from_xyz;
  SrgbMatrices() {
    const double xy[4][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, {0.3127, 0.3290}};
    auto xyz = [&](int i) {
      return Vec3d{xy[i][0] / xy[i][1], 1.0, (1.0 - xy[i][0] - xy[i][1]) / xy[i][1]};
    };
    Mat3 p;  // columns = primaries' XYZ with Y = 1
    for (int c = 0; c < 3; ++c) {
      Vec3d v = xyz(c);
      for (int r = 0; r < 3; ++r) p[r][c] = v[r];
    }
    const Vec3d scale = mul(inverse(p), xyz(3));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) to_xyz[r][c] = p[r][c] * scale[c];
    from_xyz = inverse(to_xyz);
  }
};

const SrgbMatrices& srgb() {
  static const SrgbMatrices m;
  return m;
}

// ---- the sigmoid -------------------------------------------------------------------------

// S(x) = ½ + x/(2√(1+x²)), written without cancellation: for x < 0,
// S = 1 / (2 r (r − x)) with r = √(1+x²); for x ≥ 0, S = 1 − 1/(2 r (r + x)).
// Exactly in [0, 1] for every x; ±∞ and huge |x| give 1 or 0.
double sigmoid(double x) {
  if (std::fabs(x) > 1e150) return x > 0 ? 1.0 : 0.0;
  const double r = std::sqrt(1.0 + x * x);
  return x < 0 ? 0.5 / (r * (r - x)) : 1.0 - 0.5 / (r * (r + x));
}

// dS/dx = 1 / (2 (1+x²)^{3/2}).
double sigmoid_derivative(double x) {
  if (std::fabs(x) > 1e100) return 0.0;
  const double q = 1.0 + x * x;
  return 0.5 / (q * std::sqrt(q));
}

// The x for which S(x) = g, 0 < g < 1.
double sigmoid_inverse(double g) { return (g - 0.5) / std::sqrt(g * (1.0 - g)); }

// Coefficients for "0" and "1": S(∓1e10) is exactly 0 and 1 in double and in float
// (x² = 1e20 still fits a float), which infinities would not be in a naive evaluation.
constexpr double kSaturated = 1e10;

// ---- data tables for integration and fitting --------------------------------------------

struct ColourTables {
  std::array<double, kSamples> cmf[3];  // x̄, ȳ, z̄ at 360..830
  std::array<double, kSamples> d65;     // D65, 1 at 560 nm
  // D65·cmf / Σ D65·ȳ: XYZ of a reflectance under D65 is Σ s_i w_i.
  std::array<Vec3d, kSamples> d65_weight;
  Vec3d white;  // XYZ of the perfect reflector under D65 (Y = 1)
};

const ColourTables& tables() {
  static const ColourTables tab = [] {
    ColourTables t;
    const CieObserver& obs = cie1931();
    const Spectrum d65 = named_spectrum("D65");
    double norm = 0;
    for (int i = 0; i < kSamples; ++i) {
      const double l = kLambdaMin + i;
      t.cmf[0][i] = obs.x(l);
      t.cmf[1][i] = obs.y(l);
      t.cmf[2][i] = obs.z(l);
      t.d65[i] = d65(l);
      norm += t.d65[i] * t.cmf[1][i];
    }
    t.white = {0, 0, 0};
    for (int i = 0; i < kSamples; ++i) {
      for (int c = 0; c < 3; ++c) {
        t.d65_weight[i][c] = t.d65[i] * t.cmf[c][i] / norm;
        t.white[c] += t.d65_weight[i][c];
      }
    }
    return t;
  }();
  return tab;
}

// ---- CIELAB --------------------------------------------------------------------------------

constexpr double kLabEps = 216.0 / 24389.0;   // (6/29)³
constexpr double kLabKappa = 24389.0 / 27.0;  // (29/3)³

double lab_f(double t) { return t > kLabEps ? std::cbrt(t) : (kLabKappa * t + 16.0) / 116.0; }
double lab_df(double t) {
  return t > kLabEps ? 1.0 / (3.0 * std::cbrt(t) * std::cbrt(t)) : kLabKappa / 116.0;
}

Vec3d xyz_to_lab(const Vec3d& xyz, const Vec3d& white) {
  const double fx = lab_f(xyz[0] / white[0]), fy = lab_f(xyz[1] / white[1]),
               fz = lab_f(xyz[2] / white[2]);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

// d(L, a, b) / d(X, Y, Z).
Mat3 lab_jacobian(const Vec3d& xyz, const Vec3d& white) {
  const double dx = lab_df(xyz[0] / white[0]) / white[0];
  const double dy = lab_df(xyz[1] / white[1]) / white[1];
  const double dz = lab_df(xyz[2] / white[2]) / white[2];
  return Mat3{Vec3d{0.0, 116.0 * dy, 0.0}, Vec3d{500.0 * dx, -500.0 * dy, 0.0},
              Vec3d{0.0, 200.0 * dy, -200.0 * dz}};
}

// ---- the fit -------------------------------------------------------------------------------

constexpr double kT0 = kLambdaMin, kTW = kLambdaMax - kLambdaMin;  // t = (λ − kT0)/kTW

struct Eval {
  Vec3d residual;  // Lab(model) − Lab(target)
  Mat3 jacobian;   // d residual / d (a, b, c)
  double cost;     // ½ |residual|²
};

Eval evaluate(const Vec3d& coef, const Vec3d& target_lab, const ColourTables& t,
              bool with_jacobian) {
  Vec3d xyz{0, 0, 0};
  Mat3 jx{};  // d XYZ / d (a, b, c)
  for (int i = 0; i < kSamples; ++i) {
    const double u = i / kTW;
    const double x = (coef[0] * u + coef[1]) * u + coef[2];
    const double s = sigmoid(x);
    const Vec3d& w = t.d65_weight[i];
    for (int c = 0; c < 3; ++c) xyz[c] += s * w[c];
    if (with_jacobian) {
      const double ds = sigmoid_derivative(x);
      const double g[3] = {ds * u * u, ds * u, ds};
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) jx[c][k] += w[c] * g[k];
    }
  }
  Eval e;
  const Vec3d lab = xyz_to_lab(xyz, t.white);
  for (int c = 0; c < 3; ++c) e.residual[c] = lab[c] - target_lab[c];
  e.cost = 0.5 * (e.residual[0] * e.residual[0] + e.residual[1] * e.residual[1] +
                  e.residual[2] * e.residual[2]);
  if (with_jacobian) e.jacobian = mul(lab_jacobian(xyz, t.white), jx);
  return e;
}

// Levenberg–Marquardt on the 3×3 system; returns the final cost (½ |ΔLab|²).
double levenberg_marquardt(Vec3d& coef, const Vec3d& target_lab, const ColourTables& t,
                           int max_iterations, double tolerance) {
  Eval e = evaluate(coef, target_lab, t, true);
  double mu = 1e-3;
  for (int it = 0; it < max_iterations && e.cost > tolerance; ++it) {
    // Normal equations  (JᵀJ + μ diag(JᵀJ)) δ = −Jᵀ r.
    Mat3 jtj{};
    Vec3d jtr{0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b)
        for (int k = 0; k < 3; ++k) jtj[a][b] += e.jacobian[k][a] * e.jacobian[k][b];
      for (int k = 0; k < 3; ++k) jtr[a] += e.jacobian[k][a] * e.residual[k];
    }
    bool improved = false;
    for (int attempt = 0; attempt < 30; ++attempt) {
      Mat3 m = jtj;
      for (int a = 0; a < 3; ++a) m[a][a] += mu * std::max(jtj[a][a], 1e-12);
      const double d = det(m);
      if (!(std::fabs(d) > 0) || !std::isfinite(d)) {
        mu *= 10;
        continue;
      }
      Vec3d step = mul(inverse(m), jtr);
      Vec3d trial{coef[0] - step[0], coef[1] - step[1], coef[2] - step[2]};
      Eval et = evaluate(trial, target_lab, t, false);
      if (std::isfinite(et.cost) && et.cost < e.cost) {
        coef = trial;
        e = evaluate(coef, target_lab, t, true);
        mu = std::max(mu * 0.2, 1e-12);
        improved = true;
        break;
      }
      mu *= 8;
    }
    if (!improved) break;  // at a (local) minimum to machine precision
  }
  return e.cost;
}

Vec3d clamp01(const Vec3d& v) {
  Vec3d r;
  for (int c = 0; c < 3; ++c) r[c] = std::isnan(v[c]) ? 0.0 : std::clamp(v[c], 0.0, 1.0);
  return r;
}

SigmoidPolynomial grey_polynomial(double g) {
  SigmoidPolynomial p;
  if (g <= 0) p.c2 = -kSaturated;
  else if (g >= 1) p.c2 = kSaturated;
  else p.c2 = sigmoid_inverse(g);
  return p;
}

}  // namespace

// ---- observer, XYZ, sRGB ----------------------------------------------------------------

const CieObserver& cie1931() {
  static const CieObserver obs = [] {
    const auto path = data_dir() / "cie1931_2deg.csv";
    CieObserver o{load_spectrum_csv(path, 1), load_spectrum_csv(path, 2),
                  load_spectrum_csv(path, 3), 0.0};
    for (int l = kLambdaMin; l <= kLambdaMax; ++l) o.y_integral += o.y(l);
    return o;
  }();
  return obs;
}

Vec3d spectrum_to_xyz(const Spectrum& s) {
  const ColourTables& t = tables();
  Vec3d xyz{0, 0, 0};
  for (int i = 0; i < kSamples; ++i) {
    const double v = s(kLambdaMin + i);
    for (int c = 0; c < 3; ++c) xyz[c] += v * t.cmf[c][i];
  }
  return xyz;
}

Vec3d reflectance_to_xyz(const Spectrum& reflectance, const Spectrum& illuminant) {
  const ColourTables& t = tables();
  Vec3d xyz{0, 0, 0};
  double norm = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double l = kLambdaMin + i;
    const double e = illuminant(l);
    const double v = reflectance(l) * e;
    for (int c = 0; c < 3; ++c) xyz[c] += v * t.cmf[c][i];
    norm += e * t.cmf[1][i];
  }
  if (!(norm > 0))
    throw InputError("reflectance_to_xyz: the illuminant has no luminance (∫ S ȳ dλ <= 0)");
  for (double& v : xyz) v /= norm;
  return xyz;
}

std::array<double, 2> xyz_to_xy(const Vec3d& xyz) {
  const double sum = xyz[0] + xyz[1] + xyz[2];
  if (sum == 0) return {0.0, 0.0};
  return {xyz[0] / sum, xyz[1] / sum};
}

Vec3d xyz_to_linear_srgb(const Vec3d& xyz) { return mul(srgb().from_xyz, xyz); }
Vec3d linear_srgb_to_xyz(const Vec3d& rgb) { return mul(srgb().to_xyz, rgb); }

// ---- uplift ---------------------------------------------------------------------------------

double SigmoidPolynomial::operator()(double lambda_nm) const {
  return sigmoid((c0 * lambda_nm + c1) * lambda_nm + c2);
}

SigmoidPolynomial fit_sigmoid_polynomial(const Vec3d& linear_srgb) {
  const Vec3d rgb = clamp01(linear_srgb);
  if (rgb[0] == rgb[1] && rgb[1] == rgb[2]) return grey_polynomial(rgb[0]);

  const ColourTables& t = tables();
  const Vec3d target_lab = xyz_to_lab(linear_srgb_to_xyz(rgb), t.white);

  // Start at the grey of the same mean, kept off 0 and 1 where the sigmoid is flat, and
  // walk the target from that grey to the colour; each stage starts from the last one.
  const double mean = std::clamp((rgb[0] + rgb[1] + rgb[2]) / 3.0, 0.05, 0.95);
  Vec3d coef{0.0, 0.0, sigmoid_inverse(mean)};
  constexpr double kTolerance = 0.5e-12;  // ½ |ΔLab|², i.e. |ΔLab| < 1e-6
  constexpr int kStages = 6;
  for (int stage = 1; stage <= kStages; ++stage) {
    const double f = static_cast<double>(stage) / kStages;
    Vec3d mid;
    for (int c = 0; c < 3; ++c) mid[c] = mean + f * (rgb[c] - mean);
    const Vec3d lab = stage == kStages ? target_lab
                                       : xyz_to_lab(linear_srgb_to_xyz(clamp01(mid)), t.white);
    levenberg_marquardt(coef, lab, t, stage == kStages ? 200 : 30,
                        stage == kStages ? kTolerance : 1e-6);
  }

  // Back to nanometres: x = a u² + b u + c with u = (λ − kT0)/kTW.
  const double a = coef[0], b = coef[1], c = coef[2];
  SigmoidPolynomial p;
  p.c0 = a / (kTW * kTW);
  p.c1 = b / kTW - 2.0 * a * kT0 / (kTW * kTW);
  p.c2 = a * kT0 * kT0 / (kTW * kTW) - b * kT0 / kTW + c;
  return p;
}

Spectrum rgb_reflectance_spectrum(const Vec3d& linear_srgb) {
  const SigmoidPolynomial p = fit_sigmoid_polynomial(linear_srgb);
  return Spectrum::sampled(300.0, 830.0, 1.0, p);
}

Spectrum rgb_illuminant_spectrum(const Vec3d& linear_srgb) {
  Vec3d rgb;
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(linear_srgb[c]))
      throw InputError("emission colour component " + std::to_string(c) + " is not finite");
    rgb[c] = std::max(linear_srgb[c], 0.0);  // negative (out-of-gamut) parts clamp to 0
  }
  const double scale = 2.0 * std::max({rgb[0], rgb[1], rgb[2]});
  if (!(scale > 0)) return Spectrum::constant(0.0);
  const SigmoidPolynomial p =
      fit_sigmoid_polynomial({rgb[0] / scale, rgb[1] / scale, rgb[2] / scale});
  const Spectrum d65 = named_spectrum("D65");
  return Spectrum::sampled(300.0, 830.0, 1.0,
                           [&](double l) { return scale * p(l) * d65(l); });
}

// ---- many colours: the coefficient grid -----------------------------------------------------

namespace {

constexpr int kGrid = kSigmoidGridSize;

// The z (largest component) of grid node k: smoothstep(smoothstep(k / (kGrid − 1))), dense
// near 0 and 1 where the coefficients change fastest; kept off 0 (black is a grey).
double grid_z(int k) {
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  return std::max(smooth(smooth(double(k) / (kGrid - 1))), 1e-6);
}

struct SigmoidGrid {
  std::mutex mutex;
  std::vector<SigmoidPolynomial> node;  // [((axis * kGrid + zi) * kGrid + yi) * kGrid + xi]
  std::vector<unsigned char> fitted;
  std::array<double, kGrid> z{};
  SigmoidGrid() : node(size_t(3) * kGrid * kGrid * kGrid), fitted(node.size(), 0) {
    for (int k = 0; k < kGrid; ++k) z[size_t(k)] = grid_z(k);
  }
  static size_t index(int axis, int zi, int yi, int xi) {
    return ((size_t(axis) * kGrid + size_t(zi)) * kGrid + size_t(yi)) * kGrid + size_t(xi);
  }
  Vec3d colour(size_t i) const {
    const int xi = int(i % kGrid), yi = int(i / kGrid % kGrid), zi = int(i / (kGrid * kGrid) % kGrid),
              axis = int(i / (size_t(kGrid) * kGrid * kGrid));
    const double zz = z[size_t(zi)];
    Vec3d c{};
    c[size_t(axis)] = zz;
    c[size_t((axis + 1) % 3)] = zz * double(xi) / (kGrid - 1);
    c[size_t((axis + 2) % 3)] = zz * double(yi) / (kGrid - 1);
    return c;
  }
};

SigmoidGrid& sigmoid_grid() {
  static SigmoidGrid g;
  return g;
}

// A colour's cell: its axis, the lower node per coordinate and the fractions.
struct GridCell {
  int axis, xi, yi, zi;
  double fx, fy, fz;
};
GridCell grid_cell(const Vec3d& rgb, const std::array<double, kGrid>& z) {
  GridCell c{};
  c.axis = rgb[0] >= rgb[1] && rgb[0] >= rgb[2] ? 0 : (rgb[1] >= rgb[2] ? 1 : 2);
  const double zz = rgb[size_t(c.axis)];
  const double x = rgb[size_t((c.axis + 1) % 3)] / zz * (kGrid - 1),
               y = rgb[size_t((c.axis + 2) % 3)] / zz * (kGrid - 1);
  c.xi = std::min(int(x), kGrid - 2);
  c.yi = std::min(int(y), kGrid - 2);
  c.fx = x - c.xi;
  c.fy = y - c.yi;
  const auto up = std::upper_bound(z.begin(), z.end(), zz);
  c.zi = std::clamp(int(up - z.begin()) - 1, 0, kGrid - 2);
  c.fz = std::clamp((zz - z[size_t(c.zi)]) / (z[size_t(c.zi) + 1] - z[size_t(c.zi)]), 0.0, 1.0);
  return c;
}

}  // namespace

std::vector<SigmoidPolynomial> fit_sigmoid_polynomials(const std::vector<Vec3d>& linear_srgb) {
  SigmoidGrid& g = sigmoid_grid();
  std::lock_guard<std::mutex> lock(g.mutex);
  std::vector<Vec3d> rgb(linear_srgb.size());
  std::vector<GridCell> cells(linear_srgb.size());
  std::vector<size_t> missing;
  for (size_t i = 0; i < rgb.size(); ++i) {
    rgb[i] = clamp01(linear_srgb[i]);
    const Vec3d& c = rgb[i];
    if (c[0] == c[1] && c[1] == c[2]) continue;  // a grey (black included): exact
    cells[i] = grid_cell(c, g.z);
    const GridCell& k = cells[i];
    for (int d = 0; d < 8; ++d) {
      const size_t n = SigmoidGrid::index(k.axis, k.zi + (d >> 2), k.yi + ((d >> 1) & 1), k.xi + (d & 1));
      if (!g.fitted[n]) {
        g.fitted[n] = 1;
        missing.push_back(n);
      }
    }
  }
  // Fit the missing nodes on every core, a plane (fixed axis and z) per task in order of
  // (y, x): each node starts from the coefficients of its left or lower neighbour when that
  // one is fitted (Levenberg–Marquardt converges in a few steps from there), else from grey.
  std::sort(missing.begin(), missing.end());
  constexpr size_t kPlane = size_t(kGrid) * kGrid;
  std::vector<size_t> plane_start;
  for (size_t j = 0; j < missing.size(); ++j)
    if (j == 0 || missing[j] / kPlane != missing[j - 1] / kPlane) plane_start.push_back(j);
  plane_start.push_back(missing.size());
  const unsigned threads = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(),
                                                           unsigned(plane_start.size() - 1)));
  const ColourTables& t = tables();
  auto fit_node = [&](size_t n) {
    const Vec3d c = g.colour(n);
    if (c[0] == c[1] && c[1] == c[2]) return fit_sigmoid_polynomial(c);
    // a neighbour fitted before this batch, or just now by this task (in order)
    const size_t from = n % kGrid > 0 && g.fitted[n - 1] ? n - 1
                        : (n / kGrid % kGrid > 0 && g.fitted[n - kGrid] ? n - kGrid : n);
    if (from != n) {
      const SigmoidPolynomial& q = g.node[from];
      Vec3d coef{q.c0 * kTW * kTW, q.c1 * kTW + 2.0 * q.c0 * kT0 * kTW, q.c2 + q.c1 * kT0 + q.c0 * kT0 * kT0};
      const Vec3d lab = xyz_to_lab(linear_srgb_to_xyz(c), t.white);
      if (std::isfinite(coef[0] + coef[1] + coef[2]) && std::fabs(coef[2]) < 1e6 &&
          levenberg_marquardt(coef, lab, t, 50, 1e-10) < 1e-8) {
        SigmoidPolynomial p;
        p.c0 = coef[0] / (kTW * kTW);
        p.c1 = coef[1] / kTW - 2.0 * coef[0] * kT0 / (kTW * kTW);
        p.c2 = coef[0] * kT0 * kT0 / (kTW * kTW) - coef[1] * kT0 / kTW + coef[2];
        return p;
      }
    }
    return fit_sigmoid_polynomial(c);
  };
  std::vector<std::thread> pool;
  for (unsigned th = 0; th < threads; ++th)
    pool.emplace_back([&, th] {
      for (size_t r = th; r + 1 < plane_start.size(); r += threads)
        for (size_t j = plane_start[r]; j < plane_start[r + 1]; ++j) g.node[missing[j]] = fit_node(missing[j]);
    });
  for (std::thread& th : pool) th.join();

  // the interpolation, on every core
  std::vector<SigmoidPolynomial> out(rgb.size());
  auto interpolate = [&](size_t from, size_t to) {
    for (size_t i = from; i < to; ++i) {
      const Vec3d& c = rgb[i];
      if (c[0] == c[1] && c[1] == c[2]) {
        out[i] = grey_polynomial(c[0]);
        continue;
      }
      const GridCell& k = cells[i];
      SigmoidPolynomial p;
      for (int d = 0; d < 8; ++d) {
        const double w = ((d & 1) ? k.fx : 1.0 - k.fx) * (((d >> 1) & 1) ? k.fy : 1.0 - k.fy) *
                         ((d >> 2) ? k.fz : 1.0 - k.fz);
        const SigmoidPolynomial& q =
            g.node[SigmoidGrid::index(k.axis, k.zi + (d >> 2), k.yi + ((d >> 1) & 1), k.xi + (d & 1))];
        p.c0 += w * q.c0;
        p.c1 += w * q.c1;
        p.c2 += w * q.c2;
      }
      out[i] = p;
    }
  };
  const unsigned workers = rgb.size() < 4096 ? 1u : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> parts;
  for (unsigned w = 0; w < workers; ++w)
    parts.emplace_back(interpolate, rgb.size() * w / workers, rgb.size() * (w + 1) / workers);
  for (std::thread& th : parts) th.join();
  return out;
}

}  // namespace stokes
