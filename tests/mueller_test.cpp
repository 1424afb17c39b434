// The polarisation algebra (kernels/mueller.h), the complex arithmetic (complex.h) and the
// polarised Fresnel terms (fresnel_polarised.h) on the test device, against the
// conventions documented at the top of mueller.h, plus `stokes fresnel`.
//
// The kernels (tests/kernels/mueller_tests.cl) only call the header functions. Every
// expected value here is computed independently in double precision: Mueller matrices
// from Jones matrices written in this file (M_ij = ½ tr(σ_i J σ_j J†)), the rotation
// sense of circular light from the time-domain field E(t) = Re(A e^{−iωt}), Fresnel
// amplitudes from closed forms (checked here against Maxwell's boundary conditions in the
// s/p basis of convention 6) with std::complex<double>.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "device/program.h"
#include "support/device_fixture.h"
#include "support/run_command.h"

namespace stokes {
namespace {

using test::launch;
using test::out_buffer;
using test::set_args;
using test::test_device;
using cd = std::complex<double>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ================================================================ independent reference (double)

using Vec4 = std::array<double, 4>;
using Mat4 = std::array<Vec4, 4>;

// A Jones matrix acting on the field amplitudes (A_x, A_y) in a frame (x, y = d × x, d).
struct Jones {
  cd m[2][2];
};

Jones jones(cd a, cd b, cd c, cd d) { return Jones{{{a, b}, {c, d}}}; }
Jones operator*(const Jones& p, const Jones& q) {
  Jones r;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r.m[i][j] = p.m[i][0] * q.m[0][j] + p.m[i][1] * q.m[1][j];
  return r;
}
Jones dagger(const Jones& p) { return jones(std::conj(p.m[0][0]), std::conj(p.m[1][0]), std::conj(p.m[0][1]), std::conj(p.m[1][1])); }

// S0 = |A_x|² + |A_y|², S1 = |A_x|² − |A_y|², S2 + i S3 = 2 A_x* A_y (convention 3).
Vec4 stokes_of(cd ax, cd ay) {
  const cd z = 2.0 * std::conj(ax) * ay;
  return {std::norm(ax) + std::norm(ay), std::norm(ax) - std::norm(ay), z.real(), z.imag()};
}

// With σ0 = I, σ1 = diag(1, −1), σ2 = [0 1; 1 0], σ3 = [0 −i; i 0], S_k = A† σ_k A for the
// Stokes vector above, so the Mueller matrix of J is M_ij = ½ tr(σ_i J σ_j J†).
Mat4 mueller_of(const Jones& J) {
  const cd i1(0, 1);
  const Jones sigma[4] = {jones(1, 0, 0, 1), jones(1, 0, 0, -1), jones(0, 1, 1, 0), jones(0, -i1, i1, 0)};
  const Jones Jd = dagger(J);
  Mat4 M;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      const Jones p = sigma[a] * J * sigma[b] * Jd;
      M[a][b] = 0.5 * (p.m[0][0] + p.m[1][1]).real();
    }
  return M;
}

Vec4 mat_apply(const Mat4& M, const Vec4& s) {
  Vec4 r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[i] += M[i][j] * s[j];
  return r;
}
Mat4 scaled(Mat4 M, double k) {
  for (auto& row : M)
    for (double& v : row) v *= k;
  return M;
}

// Components of a field in the frame x' = x cos θ + y sin θ, y' = d × x' = −x sin θ + y cos θ
// (convention 4): A' = (A·x', A·y').
Jones jones_frame_rotation(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return jones(c, s, -s, c);
}
// Element with its axis u = (cos θ, sin θ) (counter-clockwise from x as seen toward the
// source) and v = (−sin θ, cos θ): amplitude a along u, b along v.
Jones jones_axes(double theta, cd a, cd b) {
  const double c = std::cos(theta), s = std::sin(theta);
  // a u uᵀ + b v vᵀ
  return jones(a * c * c + b * s * s, (a - b) * c * s, (a - b) * c * s, a * s * s + b * c * c);
}
// Linear polariser along θ: intensity transmittance tx along u, ty across.
Jones jones_polariser(double theta, double tx, double ty) { return jones_axes(theta, std::sqrt(tx), std::sqrt(ty)); }
// Retarder with fast axis along θ: the slow (v) amplitude lags by δ, i.e. × e^{iδ} with the
// e^{−iωt} time dependence (convention 5).
Jones jones_retarder(double theta, double delta) { return jones_axes(theta, 1.0, std::polar(1.0, delta)); }
// Optical activity: the field vector turned by α from x toward y.
Jones jones_rotator(double alpha) {
  const double c = std::cos(alpha), s = std::sin(alpha);
  return jones(c, -s, s, c);
}
std::array<cd, 2> act(const Jones& J, cd ax, cd ay) {
  return {J.m[0][0] * ax + J.m[0][1] * ay, J.m[1][0] * ax + J.m[1][1] * ay};
}

// The sense in which E(t) = Re(A e^{−iωt}) turns: +1 from x toward y (counter-clockwise for
// the observer of convention 1, who looks toward the source with x to the right and y up),
// −1 the other way, 0 for linear light.
int rotation_sense(cd ax, cd ay) {
  auto field = [&](double wt) {
    const cd e = std::polar(1.0, -wt);
    return std::array<double, 2>{(ax * e).real(), (ay * e).real()};
  };
  double turn = 0.0;  // Σ E(t) × E(t + dt) over a period
  for (int k = 0; k < 64; ++k) {
    const auto a = field(2 * kPi * k / 64), b = field(2 * kPi * (k + 1) / 64);
    turn += a[0] * b[1] - a[1] * b[0];
  }
  return turn > 1e-9 ? 1 : turn < -1e-9 ? -1 : 0;
}

// Fresnel amplitudes for incidence from index 1 onto η = n + ik (convention 6's textbook
// forms), with cos θt chosen so that the transmitted wave does not grow away from the
// interface: Im(η cos θt) >= 0 (see FresnelConvention below).
struct FresnelRef {
  cd rs, rp, ts, tp, cos_t;
};
FresnelRef fresnel_ref(double cos_i, cd eta) {
  const double sin2 = 1.0 - cos_i * cos_i;
  cd ct = std::sqrt(1.0 - sin2 / (eta * eta));
  if ((eta * ct).imag() < 0) ct = -ct;
  FresnelRef f;
  f.cos_t = ct;
  f.rs = (cos_i - eta * ct) / (cos_i + eta * ct);
  f.rp = (eta * cos_i - ct) / (eta * cos_i + ct);
  f.ts = 2.0 * cos_i / (cos_i + eta * ct);
  f.tp = 2.0 * cos_i / (eta * cos_i + ct);
  return f;
}

double wrap_pi(double a) {  // into (−π, π]
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

// ================================================================ device plumbing

const BuiltProgram& program() {
  static const BuiltProgram& p =
      test::kept_to_exit(build_program(test_device(), test::test_kernel_path("mueller_tests.cl"), test::kernel_test_options()));
  return p;
}

cl_float4 f4(double a, double b = 0, double c = 0, double d = 0) { return {{(float)a, (float)b, (float)c, (float)d}}; }
cl_float4 f4(const Vec4& v) { return f4(v[0], v[1], v[2], v[3]); }
Vec4 v4(const cl_float4& v) { return {v.s[0], v.s[1], v.s[2], v.s[3]}; }

// kernels/mueller_tests.cl op codes
enum Op : cl_int {
  kIdentity = 0,
  kRotateFrame = 1,
  kRotateFrameProduct = 2,
  kPolariser = 3,
  kPolariserRotated = 4,
  kRetarder = 5,
  kRetarderRotated = 6,
  kRotator = 7,
  kNeutral = 8,
  kDepolariser = 9,
  kFresnelR = 10,
  kFresnelT = 11,
  kFromAmplitudes = 12,
  kCrossedPolarisers = 13,
  kScaledRetarder = 14,
  kCircularAnalyser = 15,
};

struct OpCase {
  Op op;
  cl_float4 p;
  Vec4 s{1, 0, 0, 0};    // Stokes vector applied
  Vec4 row{1, 0, 0, 0};  // row multiplied from the left
};
struct OpResult {
  Mat4 m;
  Vec4 applied;  // mueller_apply(M, s)
  Vec4 row_m;    // row_times_matrix(row, M)
  Vec4 rotated;  // stokes_rotate_frame(s, p.x)
};

std::vector<OpResult> eval_ops(const std::vector<OpCase>& cases) {
  ComputeDevice& dev = test_device();
  const size_t n = cases.size();
  std::vector<cl_int> ops;
  std::vector<cl_float4> params, s, rows;
  for (const OpCase& c : cases) {
    ops.push_back(c.op);
    params.push_back(c.p);
    s.push_back(f4(c.s));
    rows.push_back(f4(c.row));
  }
  cl::Buffer ob = dev.upload(ops, "ops"), pb = dev.upload(params, "params"), sb = dev.upload(s, "stokes"),
             rb = dev.upload(rows, "rows");
  cl::Buffer out = dev.buffer(7 * n * sizeof(cl_float4), "results");
  cl::Kernel k = make_kernel(program(), "mueller_eval");
  set_args(k, (cl_int)n, ob, pb, sb, rb, out);
  launch(k, n);
  const std::vector<cl_float4> v = dev.download<cl_float4>(out, 7 * n, "results");
  std::vector<OpResult> r(n);
  for (size_t i = 0; i < n; ++i) {
    for (int k2 = 0; k2 < 4; ++k2) r[i].m[k2] = v4(v[7 * i + k2]);
    r[i].applied = v4(v[7 * i + 4]);
    r[i].row_m = v4(v[7 * i + 5]);
    r[i].rotated = v4(v[7 * i + 6]);
  }
  return r;
}
OpResult eval_op(const OpCase& c) { return eval_ops({c})[0]; }

std::string str(const Vec4& v) {
  std::ostringstream o;
  o << "(" << v[0] << ", " << v[1] << ", " << v[2] << ", " << v[3] << ")";
  return o.str();
}
std::string str(const Mat4& m) {
  std::ostringstream o;
  for (const Vec4& r : m) o << "\n    " << str(r);
  return o.str();
}

::testing::AssertionResult near(const Vec4& got, const Vec4& want, double tol) {
  for (int i = 0; i < 4; ++i)
    if (!(std::abs(got[i] - want[i]) <= tol))
      return ::testing::AssertionFailure() << "got " << str(got) << ", expected " << str(want) << " (component " << i
                                           << " off by " << got[i] - want[i] << ", tolerance " << tol << ")";
  return ::testing::AssertionSuccess();
}
::testing::AssertionResult near(const Mat4& got, const Mat4& want, double tol) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!(std::abs(got[i][j] - want[i][j]) <= tol))
        return ::testing::AssertionFailure() << "got" << str(got) << "\n  expected" << str(want) << "\n  (element ["
                                             << i << "][" << j << "] off by " << got[i][j] - want[i][j]
                                             << ", tolerance " << tol << ")";
  return ::testing::AssertionSuccess();
}

// A float as the device sees it, back in double (expected values use the same inputs).
// Through a volatile: GCC 12.2's SLP vectoriser at -O2/-O3 drops the rounding of two
// adjacent (float) casts of doubles, e.g. in cd((float)a.real(), (float)a.imag()).
double as_float(double x) {
  volatile float f = (float)x;
  return f;
}
cd as_float(cd z) { return cd(as_float(z.real()), as_float(z.imag())); }

constexpr double kTol = 3e-6;  // float matrix elements of size ~1

// ================================================================ the reference itself

// The Jones → Mueller conversion reproduces the Stokes vector of the transformed field, and
// the S3 sign of convention 3 is the rotation sense of the time-domain field.
TEST(JonesReference, MuellerOfJonesReproducesStokesAndTheRotationSense) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 50; ++t) {
    Jones J = jones(cd(u(rng), u(rng)), cd(u(rng), u(rng)), cd(u(rng), u(rng)), cd(u(rng), u(rng)));
    const cd ax(u(rng), u(rng)), ay(u(rng), u(rng));
    const auto out = act(J, ax, ay);
    ASSERT_TRUE(near(mat_apply(mueller_of(J), stokes_of(ax, ay)), stokes_of(out[0], out[1]), 1e-12));
  }
  // A = (1, i)/√2: E = (cos ωt, sin ωt)/√2 turns from x toward y, and S3 = +1.
  const cd i1(0, 1);
  EXPECT_EQ(rotation_sense(1.0, i1), +1);
  EXPECT_TRUE(near(stokes_of(1 / std::sqrt(2.0), i1 / std::sqrt(2.0)), {1, 0, 0, 1}, 1e-15));
  EXPECT_EQ(rotation_sense(1.0, -i1), -1);
  EXPECT_EQ(rotation_sense(1.0, 0.5), 0);
}

// ================================================================ Mueller algebra

// Convention 4, independently: R(θ) is the Mueller matrix of re-expressing the field in the
// frame x' = x cos θ + y sin θ; R(a)R(b) = R(a + b); R(π) = I; stokes_rotate_frame,
// mueller_apply and row_times_matrix agree with it.
TEST(MuellerAlgebra, FrameRotationFollowsConvention4AndComposes) {
  const std::vector<double> angles = {-2.0, -kPi / 4, 0.0, 0.3, kPi / 4, 1.0, kPi / 2, 2.5, kPi};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<OpCase> cases;
  for (double a : angles) {
    OpCase c{kRotateFrame, f4(a)};
    c.s = {1.0, u(rng) * 0.5, u(rng) * 0.5, u(rng) * 0.5};
    c.row = {u(rng), u(rng), u(rng), u(rng)};
    cases.push_back(c);
  }
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < angles.size(); ++i) {
    SCOPED_TRACE("theta = " + std::to_string(angles[i]));
    const double theta = as_float(angles[i]);
    const Mat4 want = mueller_of(jones_frame_rotation(theta));
    EXPECT_TRUE(near(r[i].m, want, kTol)) << "mueller_rotate_frame";
    EXPECT_TRUE(near(r[i].rotated, mat_apply(want, cases[i].s), kTol)) << "stokes_rotate_frame";
    EXPECT_TRUE(near(r[i].applied, mat_apply(r[i].m, cases[i].s), 1e-6)) << "mueller_apply: M·S";
    Vec4 rm{};
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) rm[j] += cases[i].row[k] * r[i].m[k][j];
    EXPECT_TRUE(near(r[i].row_m, rm, 1e-6)) << "row_times_matrix: row·M";
  }
  // R(π) is the identity (a frame turned half-way round describes linear light the same).
  EXPECT_TRUE(near(r.back().m, mueller_of(jones(1, 0, 0, 1)), 1e-6)) << "R(pi)";

  // composition, through mueller_mul
  std::vector<OpCase> prod;
  const std::vector<std::pair<double, double>> pairs = {{0.3, 0.4}, {-1.0, 2.2}, {kPi / 8, kPi / 8}, {2.0, -2.0}, {1.3, 2.9}};
  for (auto [a, b] : pairs) {
    prod.push_back({kRotateFrameProduct, f4(a, b)});
    prod.push_back({kRotateFrame, f4(a + b)});
  }
  const std::vector<OpResult> pr = eval_ops(prod);
  for (size_t i = 0; i < pairs.size(); ++i) {
    SCOPED_TRACE("a = " + std::to_string(pairs[i].first) + ", b = " + std::to_string(pairs[i].second));
    EXPECT_TRUE(near(pr[2 * i].m, pr[2 * i + 1].m, kTol)) << "R(a) R(b) = R(a + b)";
    EXPECT_TRUE(near(pr[2 * i].m, mueller_of(jones_frame_rotation(as_float(pairs[i].first) + as_float(pairs[i].second))), kTol));
  }
}

// Horizontal light re-expressed in a frame turned by +45° lies along x' − y', i.e. −45° in
// the new frame: (1, 0, −1, 0); by −45°: (1, 0, +1, 0).
TEST(MuellerAlgebra, HorizontalLightInAFrameTurnedBy45Degrees) {
  OpCase plus{kRotateFrame, f4(kPi / 4), {1, 1, 0, 0}}, minus{kRotateFrame, f4(-kPi / 4), {1, 1, 0, 0}};
  const std::vector<OpResult> r = eval_ops({plus, minus});
  EXPECT_TRUE(near(r[0].applied, {1, 0, -1, 0}, kTol)) << "frame rotated by +45 deg (mueller_rotate_frame)";
  EXPECT_TRUE(near(r[0].rotated, {1, 0, -1, 0}, kTol)) << "frame rotated by +45 deg (stokes_rotate_frame)";
  EXPECT_TRUE(near(r[1].applied, {1, 0, 1, 0}, kTol)) << "frame rotated by -45 deg";
  EXPECT_TRUE(near(r[1].rotated, {1, 0, 1, 0}, kTol)) << "frame rotated by -45 deg";
  // the same from the field: A = (1, 0) in the frame turned by +45°
  const auto a = act(jones_frame_rotation(kPi / 4), 1.0, 0.0);
  EXPECT_TRUE(near(stokes_of(a[0], a[1]), {1, 0, -1, 0}, 1e-15));
}

// Optical activity by +45° turns horizontal light into +45° light; any angle matches the
// Jones rotator.
TEST(MuellerAlgebra, RotatorTurnsLinearPolarisationCounterClockwise) {
  std::vector<OpCase> cases = {{kRotator, f4(kPi / 4), {1, 1, 0, 0}}};
  const std::vector<double> angles = {-1.2, 0.1, 0.7, kPi / 2, 2.0};
  for (double a : angles) cases.push_back({kRotator, f4(a), {1, 0.6, -0.3, 0.2}});
  const std::vector<OpResult> r = eval_ops(cases);
  EXPECT_TRUE(near(r[0].applied, {1, 0, 1, 0}, kTol)) << "mueller_rotator(+45 deg) on horizontal light";
  for (size_t i = 0; i < angles.size(); ++i) {
    const Mat4 want = mueller_of(jones_rotator(as_float(angles[i])));
    EXPECT_TRUE(near(r[i + 1].m, want, kTol)) << "mueller_rotator(" << angles[i] << ")";
  }
}

// Malus's law, crossed polarisers, the extinction ratio.
TEST(MuellerAlgebra, LinearPolariserObeysMalusAndLeaksOneOverExtinction) {
  std::vector<OpCase> cases;
  std::vector<double> thetas;
  for (int k = 0; k <= 12; ++k) thetas.push_back(-kPi / 2 + k * kPi / 12);
  for (double th : thetas) {
    const Vec4 lin{1, std::cos(2 * th), std::sin(2 * th), 0};
    cases.push_back({kPolariser, f4(1.0, 0.0), lin});  // ideal (extinction 0 = none leaks)
    cases.push_back({kPolariser, f4(0.8, 0.0), lin});
  }
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < thetas.size(); ++i) {
    const double c2 = std::cos(thetas[i]) * std::cos(thetas[i]);
    SCOPED_TRACE("input linear at " + std::to_string(thetas[i] / kDeg) + " deg");
    EXPECT_NEAR(r[2 * i].applied[0], c2, kTol) << "Malus: S0 = cos^2(theta)";
    EXPECT_TRUE(near(r[2 * i].applied, {c2, c2, 0, 0}, kTol)) << "output is x-polarised";
    EXPECT_NEAR(r[2 * i + 1].applied[0], 0.8 * c2, kTol) << "Malus with t = 0.8";
  }

  // Crossed: unpolarised light through a polariser along x, then one along y.
  const double t = 0.9, e = 1000.0;
  const std::vector<OpResult> x = eval_ops({
      {kCrossedPolarisers, f4(1.0, 0.0, kPi / 2), {1, 0, 0, 0}},
      {kCrossedPolarisers, f4(t, e, kPi / 2), {1, 0, 0, 0}},
      {kPolariser, f4(t, e), {1, 1, 0, 0}},
      {kPolariser, f4(t, e), {1, -1, 0, 0}},
      {kPolariser, f4(t, e), {1, 0, 0, 0}},
  });
  EXPECT_TRUE(near(x[0].m, Mat4{}, kTol)) << "ideal crossed polarisers block everything";
  // amplitudes diag(√t, √(t/e)) then diag(√(t/e), √t): intensity t²/e for unpolarised light
  EXPECT_NEAR(x[1].applied[0], t * t / e, 1e-7) << "crossed polarisers with extinction ratio e leak t^2/e";
  EXPECT_NEAR(x[2].applied[0], t, kTol) << "open axis";
  EXPECT_NEAR(x[3].applied[0], t / e, 1e-7) << "blocked axis leaks t/e";
  EXPECT_NEAR(x[4].applied[0], 0.5 * (t + t / e), kTol) << "unpolarised";
  EXPECT_TRUE(near(x[2].m, mueller_of(jones_polariser(0.0, as_float(t), as_float(t) / as_float(e))), kTol))
      << "finite-extinction polariser is the diattenuator diag(sqrt t, sqrt(t/e))";
}

// mueller_rotated_element(polariser, θ) = ½[1 c s 0; c c² cs 0; s cs s² 0; 0 0 0 0] and, with a
// finite extinction, the Jones polariser along θ.
TEST(MuellerAlgebra, RotatedPolariserMatchesTheClosedForm) {
  const std::vector<double> thetas = {-1.0, -kPi / 4, 0.0, 0.2, kPi / 6, kPi / 4, 1.1, kPi / 2, 2.7};
  std::vector<OpCase> cases;
  for (double th : thetas) {
    cases.push_back({kPolariserRotated, f4(1.0, 0.0, th)});
    cases.push_back({kPolariserRotated, f4(0.7, 50.0, th)});
  }
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < thetas.size(); ++i) {
    const double th = as_float(thetas[i]), c = std::cos(2 * th), s = std::sin(2 * th);
    const Mat4 closed = {Vec4{0.5, 0.5 * c, 0.5 * s, 0}, Vec4{0.5 * c, 0.5 * c * c, 0.5 * c * s, 0},
                         Vec4{0.5 * s, 0.5 * c * s, 0.5 * s * s, 0}, Vec4{0, 0, 0, 0}};
    EXPECT_TRUE(near(r[2 * i].m, closed, kTol)) << "ideal polariser at " << thetas[i] / kDeg << " deg";
    EXPECT_TRUE(near(r[2 * i].m, mueller_of(jones_polariser(th, 1.0, 0.0)), kTol));
    EXPECT_TRUE(near(r[2 * i + 1].m, mueller_of(jones_polariser(th, as_float(0.7), as_float(0.7) / 50.0)), kTol))
        << "polariser t = 0.7, extinction 50, at " << thetas[i] / kDeg << " deg";
  }
}

// A quarter-wave plate with its fast axis at +45° turns horizontal light into circular
// light. Jones: A = (1, 0) → ½((1 + i), (1 − i)), so A_x* A_y = −i/2 and S3 = −1, and the
// field turns from x toward −y: clockwise for the observer looking toward the source,
// right-handed in Born & Wolf's naming. At −45°: S3 = +1, counter-clockwise.
TEST(MuellerAlgebra, QuarterWavePlateMakesCircularLightOfTheDocumentedHandedness) {
  const auto a = act(jones_retarder(kPi / 4, kPi / 2), 1.0, 0.0);
  ASSERT_TRUE(near(stokes_of(a[0], a[1]), {1, 0, 0, -1}, 1e-15));
  ASSERT_EQ(rotation_sense(a[0], a[1]), -1) << "S3 < 0 must turn from x toward -y (convention 3)";
  const auto b = act(jones_retarder(-kPi / 4, kPi / 2), 1.0, 0.0);
  ASSERT_TRUE(near(stokes_of(b[0], b[1]), {1, 0, 0, 1}, 1e-15));
  ASSERT_EQ(rotation_sense(b[0], b[1]), +1);

  const std::vector<OpResult> r = eval_ops({{kRetarderRotated, f4(kPi / 2, kPi / 4), {1, 1, 0, 0}},
                                            {kRetarderRotated, f4(kPi / 2, -kPi / 4), {1, 1, 0, 0}}});
  EXPECT_TRUE(near(r[0].applied, {1, 0, 0, -1}, kTol)) << "quarter-wave plate, fast axis at +45 deg";
  EXPECT_TRUE(near(r[1].applied, {1, 0, 0, 1}, kTol)) << "quarter-wave plate, fast axis at -45 deg";

  // The circular analyser of docs/scene-format.md (quarter-wave plate at 45°, then a
  // horizontal polariser) passes S3 > 0 (counter-clockwise) light and blocks S3 < 0.
  const Jones analyser = jones_polariser(0.0, 1.0, 0.0) * jones_retarder(kPi / 4, kPi / 2);
  const cd i1(0, 1);
  const double h = 1 / std::sqrt(2.0);
  const auto ccw = act(analyser, h, h * i1), cw = act(analyser, h, -h * i1);
  ASSERT_NEAR(stokes_of(ccw[0], ccw[1])[0], 1.0, 1e-12);
  ASSERT_NEAR(stokes_of(cw[0], cw[1])[0], 0.0, 1e-12);
  const std::vector<OpResult> ca =
      eval_ops({{kCircularAnalyser, f4(0), {1, 0, 0, 1}}, {kCircularAnalyser, f4(0), {1, 0, 0, -1}}});
  EXPECT_TRUE(near(ca[0].m, mueller_of(analyser), kTol)) << "circular analyser";
  EXPECT_NEAR(ca[0].applied[0], 1.0, kTol) << "the circular analyser passes S3 = +1";
  EXPECT_NEAR(ca[1].applied[0], 0.0, kTol) << "the circular analyser blocks S3 = -1";
}

// Half-wave plate at 22.5° mirrors horizontal light about its axis: +45° light. Any
// retarder at any angle matches Jones.
TEST(MuellerAlgebra, RetardersMatchJonesCalculus) {
  const OpResult h = eval_op({kRetarderRotated, f4(kPi, kPi / 8), {1, 1, 0, 0}});
  EXPECT_TRUE(near(h.applied, {1, 0, 1, 0}, kTol)) << "half-wave plate at 22.5 deg on horizontal light";
  std::vector<OpCase> cases;
  std::vector<std::pair<double, double>> dt;
  for (double delta : {0.0, 0.4, kPi / 2, 2.0, kPi, 4.0})
    for (double th : {0.0, 0.3, -0.9, kPi / 3}) {
      dt.push_back({delta, th});
      cases.push_back({kRetarderRotated, f4(delta, th)});
    }
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < r.size(); ++i)
    EXPECT_TRUE(near(r[i].m, mueller_of(jones_retarder(as_float(dt[i].second), as_float(dt[i].first))), kTol))
        << "retarder delta = " << dt[i].first << " at " << dt[i].second << " rad";
  // unrotated: convention 5's matrix, from A_y → A_y e^{iδ}
  const OpResult q = eval_op({kRetarder, f4(0.7)});
  EXPECT_TRUE(near(q.m, mueller_of(jones(1, 0, 0, std::polar(1.0, as_float(0.7)))), kTol));
  const OpResult sr = eval_op({kScaledRetarder, f4(0.7, 0.25)});
  EXPECT_TRUE(near(sr.m, scaled(q.m, 0.25), 1e-7)) << "mueller_scaled";
}

// mueller_from_amplitudes = the Mueller matrix of diag(a_s, a_p).
TEST(MuellerAlgebra, FromAmplitudesIsTheMuellerMatrixOfTheDiagonalJonesMatrix) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<OpCase> cases;
  for (int k = 0; k < 20; ++k) cases.push_back({kFromAmplitudes, f4(u(rng), u(rng), u(rng), u(rng))});
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < r.size(); ++i) {
    const cl_float4& p = cases[i].p;
    EXPECT_TRUE(near(r[i].m, mueller_of(jones(cd(p.s[0], p.s[1]), 0, 0, cd(p.s[2], p.s[3]))), kTol)) << "case " << i;
  }
}

// Every element maps physical Stokes vectors (S0 >= |S1, S2, S3|) to physical ones; the
// non-depolarising ones keep fully polarised light fully polarised.
TEST(MuellerAlgebra, PhysicalMatricesKeepStokesVectorsPhysical) {
  struct Element {
    Op op;
    cl_float4 p;
    bool pure;
    std::string name;
  };
  const std::vector<Element> elements = {
      {kRotateFrame, f4(0.77), true, "frame rotation"},
      {kPolariser, f4(1.0, 0.0), true, "ideal polariser"},
      {kPolariserRotated, f4(0.8, 30.0, 0.6), true, "rotated polariser, extinction 30"},
      {kRetarderRotated, f4(1.1, -0.4), true, "rotated retarder"},
      {kRotator, f4(0.9), true, "rotator"},
      {kNeutral, f4(0.6), true, "neutral filter"},
      {kDepolariser, f4(0.7), false, "depolariser"},
      {kFresnelR, f4(std::cos(70 * kDeg), 1.5, 0.0), true, "dielectric reflection at 70 deg"},
      {kFresnelR, f4(std::cos(60 * kDeg), 1 / 1.5, 0.0), true, "total internal reflection at 60 deg"},
      {kFresnelR, f4(std::cos(75 * kDeg), 0.18, 3.43), true, "gold at 75 deg"},
      {kFresnelT, f4(std::cos(50 * kDeg), 1.5, 0.0), true, "dielectric transmission at 50 deg"},
      {kCrossedPolarisers, f4(0.9, 100.0, 1.2), true, "two polarisers"},
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<OpCase> cases;
  std::vector<double> dop;  // degree of polarisation of the input
  for (const Element& e : elements)
    for (int k = 0; k < 200; ++k) {
      const double z = 2 * u(rng) - 1, phi = 2 * kPi * u(rng), rho = std::sqrt(1 - z * z);
      const double p = k < 150 ? 1.0 : u(rng);
      cases.push_back({e.op, e.p, {1.0, p * rho * std::cos(phi), p * rho * std::sin(phi), p * z}});
      dop.push_back(p);
    }
  const std::vector<OpResult> r = eval_ops(cases);
  for (size_t i = 0; i < r.size(); ++i) {
    const Element& e = elements[i / 200];
    const Vec4& s = r[i].applied;
    const double pol = std::sqrt(s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
    ASSERT_GE(s[0], pol - 1e-5) << e.name << ": unphysical output " << str(s) << " from " << str(cases[i].s);
    if (e.pure && dop[i] == 1.0)
      ASSERT_NEAR(pol, s[0], 3e-6 + 1e-5 * s[0]) << e.name << ": fully polarised input " << str(cases[i].s)
                                         << " came out partially polarised " << str(s);
    if (!e.pure) ASSERT_TRUE(near(s, {0.7, 0, 0, 0}, 1e-6)) << e.name;
  }
}

// ================================================================ frames

struct V3 {
  double x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 unit(V3 a) { return (1.0 / std::sqrt(dot(a, a))) * a; }

// frame_angle(x_from, x_to, d) = θ with x_to = x_from cos θ + (d × x_from) sin θ, and
// stokes_rotate_frame by it re-expresses a field's Stokes vector in the new frame (the
// Stokes vectors of a 3-D complex field projected on each frame, in double). frame_s is
// ⊥ both its arguments, frame_any ⊥ d; both unit.
TEST(Frames, FrameAngleIsTheRotationAboutTheDirection) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<cl_float4> from, to, dirs, stokes;
  std::vector<double> thetas;
  std::vector<Vec4> expected;
  auto add = [&](V3 d, V3 xf, double theta, V3 ere, V3 eim) {
    const V3 yf = cross(d, xf), xt = std::cos(theta) * xf + std::sin(theta) * yf, yt = cross(d, xt);
    auto proj = [&](V3 a) { return cd(dot(ere, a), dot(eim, a)); };  // field component along a
    from.push_back(f4(xf.x, xf.y, xf.z));
    to.push_back(f4(xt.x, xt.y, xt.z));
    dirs.push_back(f4(d.x, d.y, d.z));
    stokes.push_back(f4(stokes_of(proj(xf), proj(yf))));
    expected.push_back(stokes_of(proj(xt), proj(yt)));
    thetas.push_back(theta);
  };
  // d = z, x = x: the frame y is +y, so x_to = y is +90°
  add({0, 0, 1}, {1, 0, 0}, kPi / 2, {1, 0.3, 0}, {0, 0.5, 0});
  for (int k = 0; k < 100; ++k) {
    const V3 d = unit({u(rng), u(rng), u(rng)});
    V3 xf = unit(cross(d, {u(rng), u(rng), u(rng)}));
    const double theta = 3.1 * u(rng);
    add(d, xf, theta, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)});
  }
  const size_t n = thetas.size();
  // frame_s with w ∥ n: any unit vector ⊥ n
  const std::vector<V3> degenerate = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, unit({1, 1, 1})};
  for (V3 d : degenerate) {
    from.push_back(f4(d.x, d.y, d.z));
    to.push_back(f4(d.x, d.y, d.z));
    dirs.push_back(f4(d.x, d.y, d.z));
    stokes.push_back(f4(1, 0, 0, 0));
  }
  const size_t total = from.size();
  ComputeDevice& dev = test_device();
  cl::Buffer a = dev.upload(from, "x_from"), b = dev.upload(to, "x_to"), c = dev.upload(dirs, "d"),
             s = dev.upload(stokes, "stokes");
  cl::Buffer out = dev.buffer(3 * total * sizeof(cl_float4), "frames");
  cl::Kernel k = make_kernel(program(), "frame_eval");
  set_args(k, (cl_int)total, a, b, c, s, out);
  launch(k, total);
  const std::vector<cl_float4> v = dev.download<cl_float4>(out, 3 * total, "frames");
  for (size_t i = 0; i < total; ++i) {
    const V3 d = {dirs[i].s[0], dirs[i].s[1], dirs[i].s[2]}, w = {from[i].s[0], from[i].s[1], from[i].s[2]};
    const V3 fs = {v[3 * i + 1].s[0], v[3 * i + 1].s[1], v[3 * i + 1].s[2]};
    const V3 fa = {v[3 * i + 2].s[0], v[3 * i + 2].s[1], v[3 * i + 2].s[2]};
    EXPECT_NEAR(dot(fs, fs), 1.0, 1e-5) << "frame_s not unit, case " << i;
    EXPECT_NEAR(dot(fs, d), 0.0, 1e-5) << "frame_s not perpendicular to n, case " << i;
    if (i < n) EXPECT_NEAR(dot(fs, w), 0.0, 1e-5) << "frame_s not perpendicular to w, case " << i;
    EXPECT_NEAR(dot(fa, fa), 1.0, 1e-5) << "frame_any not unit, case " << i;
    EXPECT_NEAR(dot(fa, d), 0.0, 1e-5) << "frame_any not perpendicular to d, case " << i;
    if (i >= n) continue;
    const double angle = v[3 * i].s[0];
    EXPECT_NEAR(wrap_pi(angle - thetas[i]), 0.0, 3e-6) << "frame_angle, case " << i << ": got " << angle
                                                       << ", expected " << thetas[i];
    const Vec4 rotated = {stokes[i].s[0], v[3 * i].s[1], v[3 * i].s[2], v[3 * i + 1].s[3]};
    const double scale = std::max(1.0, expected[i][0]);
    EXPECT_TRUE(near(rotated, expected[i], 1e-5 * scale)) << "Stokes vector re-expressed via frame_angle, case " << i;
  }
  EXPECT_NEAR(v[0].s[0], kPi / 2, 1e-6) << "d = z, x_from = x, x_to = y: +90 deg";
  // the same re-expression by mueller_rotate_frame_between (no angle: the frames' cosine
  // and sine), as the polarised shade kernels use it
  cl::Buffer rot = dev.buffer(total * sizeof(cl_float4), "rotated");
  cl::Kernel kr = make_kernel(program(), "frame_rotation_eval");
  set_args(kr, (cl_int)total, a, b, c, s, rot);
  launch(kr, total);
  const std::vector<cl_float4> r = dev.download<cl_float4>(rot, total, "rotated");
  for (size_t i = 0; i < n; ++i) {
    const Vec4 got = {r[i].s[0], r[i].s[1], r[i].s[2], r[i].s[3]};
    const double scale = std::max(1.0, expected[i][0]);
    EXPECT_TRUE(near(got, expected[i], 1e-5 * scale)) << "Stokes vector re-expressed via mueller_rotate_frame_between, case " << i;
  }
}

// fresnel_lanes.h: the reflection amplitudes of a whole batch as vectors (what the polarised
// shade kernels use) equal the scalar ones lane by lane, for conductors, dielectrics seen
// from outside and inside (total internal reflection), normal and grazing incidence.
TEST(FresnelLanes, BatchAmplitudesEqualTheScalarOnes) {
  std::vector<cl_float4> in;
  for (float c : {1.0f, 0.9f, 0.5f, 0.2f, 0.01f, 0.0f})
    for (cl_float4 m : {cl_float4{{0, 0.2f, 3.0f, 0.05f}}, cl_float4{{0, 1.5f, 0.0f, 0.01f}},
                        cl_float4{{0, 0.6667f, 0.0f, 0.02f}}, cl_float4{{0, 2.4f, 0.1f, 0.0f}},
                        cl_float4{{0, 0.05f, 5.0f, 0.1f}}}) {
      m.s[0] = c;
      in.push_back(m);
    }
  ComputeDevice& dev = test_device();
  cl::Buffer inb = dev.upload(in, "batches"), out = dev.buffer(in.size() * sizeof(float), "differences");
  cl::Kernel k = make_kernel(program(), "fresnel_lanes_eval");
  set_args(k, (cl_int)in.size(), inb, out);
  launch(k, in.size());
  const std::vector<float> d = dev.download<float>(out, in.size(), "differences");
  for (size_t i = 0; i < in.size(); ++i)
    EXPECT_LE(d[i], 2e-6f) << "cos " << in[i].s[0] << ", n " << in[i].s[1] << " + lane · " << in[i].s[3] << ", k "
                           << in[i].s[2];
}

// ================================================================ complex.h

struct ComplexOut {
  cd sqrt_a, div_ab, mul_ab, conj_a;
  double abs2_a, arg_a;
  cd make_a;
};
std::vector<ComplexOut> eval_complex(const std::vector<std::pair<cd, cd>>& in_pairs) {
  ComputeDevice& dev = test_device();
  std::vector<cl_float4> in;
  for (auto [a, b] : in_pairs) in.push_back(f4(a.real(), a.imag(), b.real(), b.imag()));
  const size_t n = in.size();
  cl::Buffer ib = dev.upload(in, "complex in");
  cl::Buffer out = dev.buffer(3 * n * sizeof(cl_float4), "complex out");
  cl::Kernel k = make_kernel(program(), "complex_eval");
  set_args(k, (cl_int)n, ib, out);
  launch(k, n);
  const std::vector<cl_float4> v = dev.download<cl_float4>(out, 3 * n, "complex out");
  std::vector<ComplexOut> r(n);
  for (size_t i = 0; i < n; ++i) {
    const cl_float4 *p = &v[3 * i];
    r[i] = {cd(p[0].s[0], p[0].s[1]), cd(p[0].s[2], p[0].s[3]), cd(p[1].s[0], p[1].s[1]), cd(p[1].s[2], p[1].s[3]),
            p[2].s[0], p[2].s[1], cd(p[2].s[2], p[2].s[3])};
  }
  return r;
}

// c_sqrt is the principal square root (Re >= 0), with the sign of a zero imaginary part
// deciding the side of the cut: √(−4 + 0i) = 2i, √(−4 − 0i) = −2i (C99 csqrt).
TEST(ComplexArithmetic, SqrtIsThePrincipalBranch) {
  const double z = 0.0;
  const std::vector<std::pair<cd, cd>> cases = {
      {{4, 0}, {2, 0}},   {{-4, z}, {0, 2}},  {{-4, -z}, {0, -2}}, {{0, 2}, {1, 1}},     {{0, -2}, {1, -1}},
      {{-3, 4}, {1, 2}},  {{-3, -4}, {1, -2}}, {{3, -4}, {2, -1}},  {{3, 4}, {2, 1}},     {{0, 0}, {0, 0}},
      {{-1e-3, 1e-9}, {}}, {{1e30, 1e30}, {}},   {{-1e30, -3e29}, {}},
      {{0.7, -1e-20}, {}}, {{-0.25, 1e-12}, {}}, {{2.5e-8, -1e-8}, {}}};
  std::vector<std::pair<cd, cd>> in;
  for (auto& c : cases) in.push_back({c.first, cd(1, 0)});
  // the signed zero must reach the device as written
  ASSERT_TRUE(std::signbit((float)cases[2].first.imag()));
  const std::vector<ComplexOut> r = eval_complex(in);
  for (size_t i = 0; i < cases.size(); ++i) {
    const cd a = as_float(cases[i].first);
    const cd want = std::sqrt(a);  // libstdc++: csqrt, principal branch, signed zeros honoured
    if (cases[i].second != cd(0, 0) || a == cd(0, 0)) {
      ASSERT_NEAR(std::abs(want - cases[i].second), 0.0, 1e-12 * std::abs(want) + 1e-300) << "reference, case " << i;
    }
    const cd got = r[i].sqrt_a;
    EXPECT_LE(std::abs(got - want), 2e-7 * std::abs(want)) << "c_sqrt(" << a << ") = " << got << ", expected " << want;
    EXPECT_GE(got.real(), 0.0) << "c_sqrt(" << a << ")";
  }
  EXPECT_FALSE(std::signbit(r[1].sqrt_a.imag())) << "c_sqrt(-4 + 0i) must be +2i";
  EXPECT_TRUE(std::signbit(r[2].sqrt_a.imag())) << "c_sqrt(-4 - 0i) must be -2i";
}

// c_sqrt of numbers whose |a|² underflows in float (|a| < ~1e-19 on devices that flush
// denormals, ~1e-23 otherwise). complex.h tests m = sqrt(sqrt(c_abs2(a))) == 0 to detect a
// zero argument, so such numbers come back as 0 although their root is ~1e-12.
TEST(ComplexArithmetic, SqrtOfTinyMagnitudes) {
  const std::vector<cd> tiny = {{1e-25, 0}, {-1e-25, 1e-26}, {3e-24, -4e-24}};
  std::vector<std::pair<cd, cd>> in;
  for (cd a : tiny) in.push_back({a, cd(1, 0)});
  const std::vector<ComplexOut> r = eval_complex(in);
  for (size_t i = 0; i < tiny.size(); ++i) {
    const cd a = as_float(tiny[i]), want = std::sqrt(a);
    EXPECT_LE(std::abs(r[i].sqrt_a - want), 1e-6 * std::abs(want))
        << "c_sqrt(" << a << ") = " << r[i].sqrt_a << ", expected " << want
        << ": complex.h's zero test `sqrt(sqrt(c_abs2(a))) == 0` underflows for |a| below ~1e-19..1e-23; "
           "test `a.x == 0.0f && a.y == 0.0f` instead";
  }
}

// c_div (Smith's algorithm) keeps full relative accuracy where |b|² would overflow or
// underflow in float; c_mul, c_conj, c_abs2, c_arg, c_make.
TEST(ComplexArithmetic, DivisionAndTheRestAreAccurate) {
  const std::vector<std::pair<cd, cd>> cases = {
      {{1, 2}, {3, 4}},         {{1, 2}, {4, -3}},          {{-5, 0.5}, {0, 2}},        {{1e30, 1e30}, {1e30, -2e30}},
      {{3e37, -1e37}, {2e37, 3e37}}, {{1e-30, 2e-30}, {3e-30, -1e-30}}, {{-2e-36, 1e-36}, {1e-36, 4e-36}},
      {{1, 0}, {1e-20, 1e20}},  {{1e20, -1e20}, {1e20, 1e-20}}, {{0.3, 0.4}, {0.3, 0.4}}, {{1, 1}, {-1e-3, 7}},
      {{2, 0}, {1.5, 0}}};
  const std::vector<ComplexOut> r = eval_complex(cases);
  for (size_t i = 0; i < cases.size(); ++i) {
    const cd a = as_float(cases[i].first);
    const cd b = as_float(cases[i].second);
    const cd q = a / b;
    EXPECT_LE(std::abs(r[i].div_ab - q), 4e-7 * std::abs(q)) << "c_div(" << a << ", " << b << ") = " << r[i].div_ab
                                                             << ", expected " << q;
    if (std::abs(a) < 1e15 && std::abs(b) < 1e15 && std::abs(a) > 1e-15 && std::abs(b) > 1e-15) {
      EXPECT_LE(std::abs(r[i].mul_ab - a * b), 3e-7 * std::abs(a * b)) << "c_mul";
      EXPECT_NEAR(r[i].abs2_a, std::norm(a), 2e-7 * std::norm(a)) << "c_abs2";
    }
    EXPECT_EQ(r[i].conj_a, std::conj(a)) << "c_conj";
    EXPECT_NEAR(r[i].arg_a, std::arg(a), 3e-7) << "c_arg";
    EXPECT_EQ(r[i].make_a, a) << "c_make";
  }
}

// ================================================================ Fresnel

struct FresnelOut {
  cd rs, rp, ts, tp, cos_t;
  Vec4 terms;  // fresnel_reflection_terms: F_s, F_p, arg r_s, arg r_p
};
std::vector<FresnelOut> eval_fresnel(const std::vector<std::pair<double, cd>>& cos_eta) {
  ComputeDevice& dev = test_device();
  std::vector<cl_float4> in;
  for (auto [c, eta] : cos_eta) in.push_back(f4(c, eta.real(), eta.imag()));
  const size_t n = in.size();
  cl::Buffer ib = dev.upload(in, "fresnel in");
  cl::Buffer out = dev.buffer(4 * n * sizeof(cl_float4), "fresnel out");
  cl::Kernel k = make_kernel(program(), "fresnel_eval");
  set_args(k, (cl_int)n, ib, out);
  launch(k, n);
  const std::vector<cl_float4> v = dev.download<cl_float4>(out, 4 * n, "fresnel out");
  std::vector<FresnelOut> r(n);
  for (size_t i = 0; i < n; ++i) {
    const cl_float4* p = &v[4 * i];
    r[i] = {cd(p[0].s[0], p[0].s[1]), cd(p[0].s[2], p[0].s[3]), cd(p[1].s[0], p[1].s[1]), cd(p[1].s[2], p[1].s[3]),
            cd(p[2].s[0], p[2].s[1]), v4(p[3])};
  }
  return r;
}

// Convention 6, checked against Maxwell: with s ⊥ the plane of incidence and p = d × s for
// each wave, E = A p (or A s) and H ∝ n d × E, the textbook r_s, r_p, t_s, t_p (with the
// non-growing cos θt) make the tangential E and H continuous at the interface — for a
// dielectric, under total internal reflection and for a metal. Host only: this validates
// the reference the device results are compared with.
TEST(FresnelConvention, TextbookAmplitudesSatisfyMaxwellInTheDocumentedBasis) {
  using C3 = std::array<cd, 3>;
  auto cross3 = [](const C3& a, const C3& b) {
    return C3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto scale3 = [](cd k, const C3& a) { return C3{k * a[0], k * a[1], k * a[2]}; };
  auto add3 = [](const C3& a, const C3& b) { return C3{a[0] + b[0], a[1] + b[1], a[2] + b[2]}; };
  const std::vector<cd> etas = {1.5, 1.0 / 1.5, cd(0.18, 3.43), cd(0.8614, 2.5926), 1.9};
  for (cd eta : etas)
    for (double deg : {0.0, 20.0, 45.0, 56.0, 70.0, 89.9}) {
      SCOPED_TRACE("eta = " + std::to_string(eta.real()) + " + " + std::to_string(eta.imag()) + "i at " +
                   std::to_string(deg) + " deg");
      const double ci = std::cos(deg * kDeg), si = std::sin(deg * kDeg);
      const FresnelRef f = fresnel_ref(ci, eta);
      // interface z = 0, incidence from z > 0 (index 1), normal +z, plane of incidence x–z
      const cd st = si / eta;  // Snell
      ASSERT_LT(std::abs(st * st + f.cos_t * f.cos_t - 1.0), 1e-12);
      ASSERT_GE((eta * f.cos_t).imag(), -1e-15) << "transmitted wave exp(i k eta (x sin t - z cos t)) grows into z < 0";
      const C3 s = {0, 1, 0};
      const C3 di = {si, 0, -ci}, dr = {si, 0, ci}, dt = {st, 0, -f.cos_t};
      const C3 pi = cross3(di, s), pr = cross3(dr, s), pt = cross3(dt, s);
      for (int pol = 0; pol < 2; ++pol) {  // 0: s wave, 1: p wave
        const cd r = pol ? f.rp : f.rs, t = pol ? f.tp : f.ts;
        const C3 Ei = pol ? pi : s, Er = scale3(r, pol ? pr : s), Et = scale3(t, pol ? pt : s);
        const C3 Hi = cross3(di, Ei), Hr = cross3(dr, Er), Ht = scale3(eta, cross3(dt, Et));
        const C3 E1 = add3(Ei, Er), H1 = add3(Hi, Hr);
        for (int c = 0; c < 2; ++c) {  // tangential: x and y
          EXPECT_LT(std::abs(E1[c] - Et[c]), 1e-12) << (pol ? "p" : "s") << " wave: tangential E component " << c;
          EXPECT_LT(std::abs(H1[c] - Ht[c]), 1e-12) << (pol ? "p" : "s") << " wave: tangential H component " << c;
        }
      }
    }
}

Mat4 fresnel_reflection_mueller_ref(double cos_i, cd eta) {
  const FresnelRef f = fresnel_ref(cos_i, eta);
  return mueller_of(jones(f.rs, 0, 0, f.rp));
}

// n = 1.5 at 0°, 45°, Brewster and 89.9°: |r_s|², |r_p|² against the real closed forms
// (Snell's law), the full Mueller matrix against the Jones matrix diag(r_s, r_p); r_p = −r_s
// at normal incidence; r_p = 0 at Brewster's angle.
TEST(Fresnel, DielectricReflectionMatchesClosedForms) {
  const double n = 1.5, brewster = std::atan(n);
  const std::vector<double> angles = {0.0, 45 * kDeg, brewster, 89.9 * kDeg};
  std::vector<std::pair<double, cd>> in;
  std::vector<OpCase> ops;
  for (double a : angles) {
    in.push_back({std::cos(a), n});
    ops.push_back({kFresnelR, f4(std::cos(a), n, 0.0)});
  }
  const std::vector<FresnelOut> f = eval_fresnel(in);
  const std::vector<OpResult> m = eval_ops(ops);
  for (size_t i = 0; i < angles.size(); ++i) {
    SCOPED_TRACE("n = 1.5 at " + std::to_string(angles[i] / kDeg) + " deg");
    const double ci = as_float(std::cos(angles[i])), si = std::sqrt(1 - ci * ci), st = si / n,
                 ct = std::sqrt(1 - st * st);
    const double rs = (ci - n * ct) / (ci + n * ct), rp = (n * ci - ct) / (n * ci + ct);
    EXPECT_NEAR(f[i].terms[0], rs * rs, 2e-6) << "|r_s|^2";
    EXPECT_NEAR(f[i].terms[1], rp * rp, 2e-6) << "|r_p|^2";
    EXPECT_NEAR(std::abs(f[i].rs - rs), 0.0, 2e-6) << "r_s = " << f[i].rs << ", expected " << rs;
    EXPECT_NEAR(std::abs(f[i].rp - rp), 0.0, 2e-6) << "r_p = " << f[i].rp << ", expected " << rp;
    EXPECT_NEAR(std::abs(f[i].cos_t - ct), 0.0, 2e-6) << "cos theta_t";
    EXPECT_TRUE(near(m[i].m, fresnel_reflection_mueller_ref(ci, n), 3e-6)) << "mueller_fresnel_reflection";
  }
  EXPECT_NEAR(std::abs(f[0].rp + f[0].rs), 0.0, 1e-7) << "normal incidence: r_p = -r_s";
  EXPECT_NEAR(f[0].terms[0], 0.04, 1e-7);
  EXPECT_TRUE(near(m[0].m, {Vec4{0.04, 0, 0, 0}, Vec4{0, 0.04, 0, 0}, Vec4{0, 0, -0.04, 0}, Vec4{0, 0, 0, -0.04}}, 1e-7))
      << "normal incidence: diag(R, R, -R, -R)";
  EXPECT_LT(std::abs(f[2].rp), 1e-6) << "Brewster's angle: r_p = " << f[2].rp;
  EXPECT_NEAR(m[2].m[2][2], 0.0, 1e-6) << "Brewster's angle: the reflection is an ideal polariser along s";
}

// R + T = 1 for unpolarised, s and p light (transmission in power units, η cos θt / cos θi),
// entering glass and leaving it below the critical angle; the transmission matrix is
// (η cos θt / cos θi) × the Mueller matrix of diag(t_s, t_p); no transmission under TIR.
TEST(Fresnel, ReflectionPlusTransmissionIsOne) {
  struct Case {
    double eta, deg;
  };
  std::vector<Case> cases;
  for (double deg = 0; deg < 90; deg += 7.5) cases.push_back({1.5, deg});
  cases.push_back({1.5, 89.9});
  for (double deg = 0; deg < 41; deg += 5) cases.push_back({1 / 1.5, deg});
  cases.push_back({1 / 1.5, 41.5});  // the critical angle is 41.81°
  const std::vector<Vec4> inputs = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, -1, 0, 0}};
  std::vector<OpCase> ops;
  for (const Case& c : cases)
    for (const Vec4& s : inputs) {
      ops.push_back({kFresnelR, f4(std::cos(c.deg * kDeg), c.eta, 0.0), s});
      ops.push_back({kFresnelT, f4(std::cos(c.deg * kDeg), c.eta), s});
    }
  // TIR: nothing transmitted, all reflected
  for (double deg : {45.0, 60.0, 85.0}) {
    ops.push_back({kFresnelR, f4(std::cos(deg * kDeg), 1 / 1.5, 0.0), {1, 0.3, -0.2, 0.5}});
    ops.push_back({kFresnelT, f4(std::cos(deg * kDeg), 1 / 1.5), {1, 0.3, -0.2, 0.5}});
  }
  const std::vector<OpResult> r = eval_ops(ops);
  size_t k = 0;
  for (const Case& c : cases) {
    const double ci = as_float(std::cos(c.deg * kDeg)), eta = as_float(c.eta);
    const FresnelRef f = fresnel_ref(ci, eta);
    const Mat4 t_ref = scaled(mueller_of(jones(f.ts, 0, 0, f.tp)), eta * f.cos_t.real() / ci);
    for (const Vec4& s : inputs) {
      SCOPED_TRACE("eta = " + std::to_string(c.eta) + " at " + std::to_string(c.deg) + " deg, input " + str(s));
      const OpResult &R = r[k++], &T = r[k++];
      EXPECT_NEAR(R.applied[0] + T.applied[0], 1.0, 3e-6) << "R = " << R.applied[0] << ", T = " << T.applied[0];
      EXPECT_TRUE(near(T.m, t_ref, 1e-5)) << "mueller_fresnel_transmission";
    }
  }
  for (double deg : {45.0, 60.0, 85.0}) {
    SCOPED_TRACE("total internal reflection at " + std::to_string(deg) + " deg");
    const OpResult &R = r[k++], &T = r[k++];
    EXPECT_NEAR(R.applied[0], 1.0, 3e-6);
    EXPECT_TRUE(near(T.m, Mat4{}, 0.0)) << "no transmission";
  }
}

// Inside glass (η = 1/1.5) beyond the critical angle: |r_s| = |r_p| = 1 and the retardance
// δ = arg r_p − arg r_s follows from the non-growing evanescent wave (cos θt = +i b,
// b = √(sin²θ/η² − 1), as fresnel_polarised.h documents):
//   r_s = (c − iηb)/(c + iηb), r_p = (ηc − ib)/(ηc + ib)
//   ⇒ tan(δ/2) = −cos θ √(sin²θ − η²) / sin²θ,
// i.e. Born & Wolf's tan(δ_BW/2) = +cos θ √(sin²θ − n²)/sin²θ with δ_BW = δ⊥ − δ∥ = −δ.
// |δ| is largest where d/du[(1 − u)(u − η²)/u²] = 0 (u = sin²θ): sin²θ_max = 2η²/(1 + η²),
// there tan(|δ|/2) = (1 − η²)/(2η): 45.24° at θ_max = 51.67° for glass of n = 1.5.
struct TirSetup {
  double eta = 1 / 1.5, crit = std::asin(1 / 1.5);
  double theta_max = std::asin(std::sqrt(2 * eta * eta / (1 + eta * eta)));
  double delta_max = -2 * std::atan((1 - eta * eta) / (2 * eta));
  std::vector<double> angles;  // incident angles (rad) as the device sees them; the last is θ_max
  std::vector<FresnelOut> f;
  std::vector<OpResult> m;
  double closed(double th) const {  // tan(δ/2) = −cos θ √(sin²θ − η²)/sin²θ
    const double s2 = std::sin(th) * std::sin(th);
    return -2 * std::atan(std::cos(th) * std::sqrt(s2 - eta * eta) / s2);
  }
  TirSetup() {
    std::vector<double> cosines;
    for (double deg = 42; deg <= 89.5; deg += 2.5) cosines.push_back(as_float(std::cos(deg * kDeg)));
    cosines.push_back(as_float(std::cos(theta_max)));
    std::vector<std::pair<double, cd>> in;
    std::vector<OpCase> ops;
    for (double c : cosines) {
      angles.push_back(std::acos(c));
      in.push_back({c, eta});
      ops.push_back({kFresnelR, f4(c, eta, 0.0)});
    }
    f = eval_fresnel(in);
    m = eval_ops(ops);
  }
  double kernel_retardance(size_t i) const { return wrap_pi(f[i].terms[3] - f[i].terms[2]); }
  double reference_retardance(size_t i) const {
    const FresnelRef r = fresnel_ref(std::cos(angles[i]), eta);
    return wrap_pi(std::arg(r.rp) - std::arg(r.rs));
  }
};

// Inside glass (η = 1/1.5) beyond the critical angle (41.81°): |r_s| = |r_p| = 1, and the
// retardance δ = arg r_p − arg r_s has the closed-form magnitude. With the non-growing
// evanescent wave (cos θt = +i b, b = √(sin²θ/η² − 1), as fresnel_polarised.h documents):
//   r_s = (c − iηb)/(c + iηb), r_p = (ηc − ib)/(ηc + ib)
//   ⇒ tan(δ/2) = −cos θ √(sin²θ − η²) / sin²θ,
// i.e. Born & Wolf's tan(δ_BW/2) = +cos θ √(sin²θ − n²)/sin²θ with δ_BW = δ⊥ − δ∥ = −δ.
// |δ| is largest where d/du[(1 − u)(u − η²)/u²] = 0 (u = sin²θ): sin²θ_max = 2η²/(1 + η²)
// = 2/(1 + 1/η²), and there tan(|δ|/2) = (1 − η²)/(2η): 45.24° at θ_max = 51.67° for n = 1.5.
TEST(Fresnel, TotalInternalReflectionIsTotalWithTheClosedFormRetardanceMagnitude) {
  const TirSetup t;
  // the reference: closed form and its extremum
  ASSERT_NEAR(t.theta_max / kDeg, 51.67, 0.01);
  ASSERT_NEAR(t.delta_max / kDeg, -45.24, 0.01);
  for (double d = -0.01; d <= 0.01; d += 0.002)
    if (std::abs(d) > 1e-9) ASSERT_GT(t.closed(t.theta_max + d), t.delta_max) << "theta_max is where |delta| peaks";
  for (size_t i = 0; i < t.angles.size(); ++i) {
    const double th = t.angles[i];
    ASSERT_GT(th, t.crit);
    SCOPED_TRACE("eta = 1/1.5 at " + std::to_string(th / kDeg) + " deg");
    ASSERT_NEAR(t.reference_retardance(i), t.closed(th), 1e-12) << "reference vs closed form";
    EXPECT_NEAR(t.f[i].terms[0], 1.0, 2e-6) << "|r_s|^2";
    EXPECT_NEAR(t.f[i].terms[1], 1.0, 2e-6) << "|r_p|^2";
    EXPECT_NEAR(std::abs(t.kernel_retardance(i)), std::abs(t.closed(th)), 2e-5) << "|retardance|";
    // the Mueller matrix of a pure retarder: diag block (1, 1), cos δ on the diagonal
    EXPECT_NEAR(t.m[i].m[0][0], 1.0, 3e-6);
    EXPECT_NEAR(t.m[i].m[0][1], 0.0, 3e-6);
    EXPECT_NEAR(t.m[i].m[2][2], std::cos(t.closed(th)), 3e-6);
    EXPECT_NEAR(std::abs(t.m[i].m[3][2]), std::abs(std::sin(t.closed(th))), 3e-6);
  }
  EXPECT_NEAR(std::abs(t.kernel_retardance(t.angles.size() - 1)), std::abs(t.delta_max), 2e-5)
      << "|retardance| at theta_max = " << t.theta_max / kDeg << " deg";
}

// The sign: the transmitted wave exp(i k η (x sin θt − z cos θt)) must not grow into the
// second medium (z < 0), so Im(η cos θt) >= 0: cos θt = +i b, as fresnel_polarised.h says,
// giving δ < 0 (and phases arg r_s, arg r_p < 0) in the e^{−iωt} convention of mueller.h.
TEST(Fresnel, TotalInternalReflectionRetardanceHasTheSignOfTheDecayingWave) {
  const TirSetup t;
  int wrong = 0;
  std::ostringstream first;
  for (size_t i = 0; i < t.angles.size(); ++i) {
    const double got = t.kernel_retardance(i), want = t.reference_retardance(i);
    const bool ok = std::abs(got - want) <= 2e-5 && t.f[i].cos_t.imag() > 0 &&
                    near(t.m[i].m, fresnel_reflection_mueller_ref(std::cos(t.angles[i]), t.eta), 3e-6);
    if (!ok && wrong++ == 0) {
      const FresnelRef ref = fresnel_ref(std::cos(t.angles[i]), t.eta);
      first << "first at " << t.angles[i] / kDeg << " deg: retardance arg(r_p) - arg(r_s) = " << got / kDeg
            << " deg, expected " << want / kDeg << " deg; fresnel_amplitudes gives cos_t = " << t.f[i].cos_t
            << ", expected " << ref.cos_t << "; r_s = " << t.f[i].rs << ", expected " << ref.rs
            << "; mueller_fresnel_reflection [3][2] = sin(delta) = " << t.m[i].m[3][2] << ", expected "
            << std::sin(want);
    }
  }
  EXPECT_EQ(wrong, 0)
      << "under total internal reflection, " << wrong << " of " << t.angles.size()
      << " angles have the growing evanescent wave (cos_t = -i b) and the opposite retardance; " << first.str()
      << ".\nCause (fresnel_polarised.h, fresnel_amplitudes): c_div((sin2_i, 0), (eta^2, 0)) has imaginary part +0, "
         "and c_make(1.0f - ratio.x, -ratio.y) turns it into -0; c_sqrt then correctly takes the principal root of "
         "(negative, -0), which is -i*sqrt(...). Fix: form the imaginary part as 0.0f - ratio.y (which is +0 for "
         "ratio.y = +0), or compute cos_t = c_sqrt(c_make(1.0f - ratio.x, 0.0f) - (0, ratio.y)) likewise.";
}

// Gold (n ≈ 0.18 + 3.43i): reflectances, phases and the Mueller matrix against std::complex
// with the principal-branch sqrt (which for k > 0 is the decaying transmitted wave).
TEST(Fresnel, ConductorMatchesComplexReference) {
  const cd gold(0.18, 3.43), copper(0.8614, 2.5926);
  struct Case {
    cd eta;
    double deg;
  };
  const std::vector<Case> cases = {{gold, 45}, {gold, 0}, {gold, 30}, {gold, 70}, {gold, 85}, {gold, 89.9},
                                   {copper, 45}, {copper, 80}};
  std::vector<std::pair<double, cd>> in;
  std::vector<OpCase> ops;
  for (const Case& c : cases) {
    in.push_back({std::cos(c.deg * kDeg), c.eta});
    ops.push_back({kFresnelR, f4(std::cos(c.deg * kDeg), c.eta.real(), c.eta.imag())});
  }
  const std::vector<FresnelOut> f = eval_fresnel(in);
  const std::vector<OpResult> m = eval_ops(ops);
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("eta = " + std::to_string(cases[i].eta.real()) + " + " + std::to_string(cases[i].eta.imag()) +
                 "i at " + std::to_string(cases[i].deg) + " deg");
    const double ci = as_float(std::cos(cases[i].deg * kDeg));
    const cd eta = as_float(cases[i].eta);
    // principal branch, directly (the reference's non-growing choice must agree for metals)
    const cd ct = std::sqrt(1.0 - (1 - ci * ci) / (eta * eta));
    const cd rs = (ci - eta * ct) / (ci + eta * ct), rp = (eta * ci - ct) / (eta * ci + ct);
    ASSERT_LT(std::abs(ct - fresnel_ref(ci, eta).cos_t), 1e-15);
    EXPECT_NEAR(f[i].terms[0], std::norm(rs), 3e-6) << "|r_s|^2";
    EXPECT_NEAR(f[i].terms[1], std::norm(rp), 3e-6) << "|r_p|^2";
    EXPECT_NEAR(wrap_pi(f[i].terms[2] - std::arg(rs)), 0.0, 1e-5) << "arg r_s = " << f[i].terms[2] << ", expected "
                                                                  << std::arg(rs);
    EXPECT_NEAR(wrap_pi(f[i].terms[3] - std::arg(rp)), 0.0, 1e-5) << "arg r_p = " << f[i].terms[3] << ", expected "
                                                                  << std::arg(rp);
    EXPECT_TRUE(near(m[i].m, mueller_of(jones(rs, 0, 0, rp)), 3e-6)) << "mueller_fresnel_reflection";
  }
  // a record of the 45° values
  std::cout << "  [gold 45 deg] |r_s|^2 = " << f[0].terms[0] << ", |r_p|^2 = " << f[0].terms[1]
            << ", arg r_s = " << f[0].terms[2] / kDeg << " deg, arg r_p = " << f[0].terms[3] / kDeg << " deg\n";
}

// ================================================================ `stokes fresnel`

struct FresnelTable {
  std::string comment;
  std::vector<std::string> columns;
  std::vector<std::array<double, 7>> rows;
};

FresnelTable run_fresnel(const std::string& args) {
  const test::CommandResult r = test::run_command(test::stokes_cli() + " fresnel " + args);
  EXPECT_EQ(r.status, 0) << "stokes fresnel " << args << ":\n" << r.output;
  FresnelTable t;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      t.comment = line;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (t.columns.empty()) {
      t.columns = cells;
      continue;
    }
    EXPECT_EQ(cells.size(), 7u) << "row: " << line;
    if (cells.size() != 7) continue;
    std::array<double, 7> row{};
    for (int i = 0; i < 7; ++i) {
      char* end = nullptr;
      row[i] = std::strtod(cells[i].c_str(), &end);
      EXPECT_TRUE(end && *end == '\0' && end != cells[i].c_str()) << "cell '" << cells[i] << "' of row: " << line;
    }
    t.rows.push_back(row);
  }
  return t;
}

const std::vector<std::string> kColumns = {"angle_deg",      "F_perp",        "F_par",         "F_avg",
                                           "phase_perp_deg", "phase_par_deg", "retardance_deg"};

// `stokes fresnel --ior 1.5 --csv --step 0.5`: 181 rows 0°..90°; F_par is smallest at the row
// nearest Brewster's angle (56.31° → 56.5°) and < 1e-4 there; F values match closed forms.
TEST(FresnelCli, DielectricTableMatchesClosedFormsAndFindsBrewster) {
  const FresnelTable t = run_fresnel("--ior 1.5 --csv --step 0.5");
  EXPECT_EQ(t.columns, kColumns);
  ASSERT_EQ(t.rows.size(), 181u);
  const double n = 1.5, brewster = std::atan(n) / kDeg;
  size_t nearest = 0, smallest = 0;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_NEAR(t.rows[i][0], 0.5 * i, 1e-9) << "angle column";
    if (std::abs(t.rows[i][0] - brewster) < std::abs(t.rows[nearest][0] - brewster)) nearest = i;
    if (t.rows[i][2] < t.rows[smallest][2]) smallest = i;
    EXPECT_NEAR(t.rows[i][3], 0.5 * (t.rows[i][1] + t.rows[i][2]), 1.5e-6) << "F_avg at " << t.rows[i][0];
    const double ci = std::cos(t.rows[i][0] * kDeg), si = std::sqrt(std::max(0.0, 1 - ci * ci)),
                 ct = std::sqrt(1 - si * si / (n * n));
    const double rs = (ci - n * ct) / (ci + n * ct), rp = (n * ci - ct) / (n * ci + ct);
    EXPECT_NEAR(t.rows[i][1], rs * rs, 3e-6) << "F_perp at " << t.rows[i][0] << " deg";
    EXPECT_NEAR(t.rows[i][2], rp * rp, 3e-6) << "F_par at " << t.rows[i][0] << " deg";
    // a dielectric: r_s < 0 always, r_p > 0 before Brewster's angle, < 0 after it
    const double expected_ret = t.rows[i][0] < brewster ? 180.0 : 0.0;
    if (std::abs(t.rows[i][0] - brewster) > 1.0 && t.rows[i][0] < 89.9)
      EXPECT_NEAR(std::abs(t.rows[i][6]), expected_ret, 1e-3) << "retardance at " << t.rows[i][0] << " deg";
  }
  EXPECT_NEAR(t.rows[nearest][0], 56.5, 1e-9);
  EXPECT_EQ(smallest, nearest) << "F_par is smallest at " << t.rows[smallest][0] << " deg";
  EXPECT_LT(t.rows[nearest][2], 1e-4) << "F_par near Brewster's angle";
  EXPECT_NEAR(t.rows[0][1], 0.04, 1e-6);
  EXPECT_NEAR(t.rows.back()[1], 1.0, 1e-6);
  EXPECT_NEAR(t.rows.back()[2], 1.0, 1e-6);
  EXPECT_NE(t.comment.find("ior 1.5"), std::string::npos) << t.comment;
}

// `stokes fresnel --metal Cu --wavelength 560 --csv` runs, and its rows match the complex
// reference for the n, k it reports.
TEST(FresnelCli, MetalTableRunsAndMatchesTheComplexReference) {
  const FresnelTable t = run_fresnel("--metal Cu --wavelength 560 --csv");
  EXPECT_EQ(t.columns, kColumns);
  ASSERT_EQ(t.rows.size(), 19u);  // default step 5°
  double n = 0, k = 0;
  const size_t at = t.comment.find("(n = ");
  ASSERT_NE(at, std::string::npos) << t.comment;
  ASSERT_EQ(std::sscanf(t.comment.c_str() + at, "(n = %lf, k = %lf)", &n, &k), 2) << t.comment;
  EXPECT_NE(t.comment.find("Cu at 560 nm"), std::string::npos) << t.comment;
  EXPECT_GT(n, 0.5);
  EXPECT_LT(n, 1.3);
  EXPECT_GT(k, 2.0);
  EXPECT_LT(k, 3.0);
  const cd eta(n, k);
  for (const auto& row : t.rows) {
    SCOPED_TRACE("Cu at " + std::to_string(row[0]) + " deg");
    const FresnelRef f = fresnel_ref(std::max(0.0, std::cos(row[0] * kDeg)), eta);
    EXPECT_NEAR(row[1], std::norm(f.rs), 1e-5) << "F_perp";
    EXPECT_NEAR(row[2], std::norm(f.rp), 1e-5) << "F_par";
    EXPECT_GE(row[1] + 1e-6, row[2]) << "F_perp >= F_par for a metal";
    EXPECT_NEAR(wrap_pi((row[4] - std::arg(f.rs) / kDeg) * kDeg), 0.0, 2e-4) << "phase_perp";
    EXPECT_NEAR(wrap_pi((row[5] - std::arg(f.rp) / kDeg) * kDeg), 0.0, 2e-4) << "phase_par";
    EXPECT_NEAR(wrap_pi((row[6] - row[5] + row[4]) * kDeg), 0.0, 2e-4) << "retardance column";
  }
}

}  // namespace
}  // namespace stokes
