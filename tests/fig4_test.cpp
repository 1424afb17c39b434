// The physics of the seed's Figure 4 images (scenes/fig4.gltf, scenes/fig4_blacklight.gltf),
// at quick settings, not their pixels:
//   * the lead-crystal block's reflection through a horizontal and a vertical camera
//     polariser matches the Fresnel prediction for each pixel's angle of incidence;
//   * under the blacklight the fluorescent floor glows in the visible, while the blacklight
//     itself is nearly invisible: its luminous efficacy is a small fraction of D65's.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <vector>

#include "scene/gltf_loader.h"
#include "spectra/colour.h"
#include "spectra/spectrum.h"
#include "support/scene_builder.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using namespace test;

const fs::path kScenes = fs::path(STOKES_TEST_DATA_DIR) / ".." / ".." / "scenes";

// The pixel-centre ray of generate.cl (unjittered).
glm::dvec3 pixel_ray(const Camera& c, int w, int h, double px, double py) {
  const double t = std::tan(0.5 * c.yfov);
  const double sx = 2.0 * px / w - 1.0, sy = 1.0 - 2.0 * py / h;
  return glm::normalize(glm::dvec3(c.forward) + sx * t * w / h * glm::dvec3(c.right) + sy * t * glm::dvec3(c.up));
}

// Ray–triangle distance (Möller–Trumbore), < 0 for a miss.
double hit_triangle(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b,
                    const glm::dvec3& c) {
  const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-14) return -1.0;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) / det;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (u < 0 || v < 0 || u + v > 1) return -1.0;
  return glm::dot(e2, q) / det;
}

std::vector<uint32_t> triangles_of(const Scene& s, const std::string& material) {
  std::vector<uint32_t> out;
  for (uint32_t t = 0; t < s.triangles.size(); ++t)
    if (s.materials[s.triangles[t].material].name == material) out.push_back(t);
  return out;
}

// Distance along (o, d) to the nearest of `tris`, < 0 for none.
double hit_any(const Scene& s, const std::vector<uint32_t>& tris, const glm::dvec3& o, const glm::dvec3& d) {
  double best = -1.0;
  for (uint32_t t : tris) {
    const auto& v = s.triangles[t].v;
    const double h = hit_triangle(o, d, s.positions[v[0]], s.positions[v[1]], s.positions[v[2]]);
    if (h > 0 && (best < 0 || h < best)) best = h;
  }
  return best;
}

// Unpolarised Fresnel reflectances of a dielectric of index n at incidence cos θ.
void fresnel(double cos_i, double n, double* Rs, double* Rp) {
  const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i)) / n, cos_t = std::sqrt(1.0 - sin_t * sin_t);
  const double rs = (cos_i - n * cos_t) / (cos_i + n * cos_t), rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
  *Rs = rs * rs;
  *Rp = rp * rp;
}

FilmImage render(const Scene& s, RenderSettings rs, int passes, bool fluorescence = true) {
  rs.fluorescence = fluorescence;
  ComputeDevice& dev = test_device();
  Renderer pt(dev, s, rs);
  for (int p = 0; p < passes; ++p) pt.render_pass();
  return pt.film();
}

TEST(Fig4, GlassReflectionThroughHorizontalAndVerticalPolarisersFollowsFresnel) {
  LoadOptions lo;
  lo.default_aspect = 16.0f / 9.0f;
  const Scene base = load_gltf(kScenes / "fig4.gltf", lo);
  ASSERT_TRUE(base.environment.has_value());
  const int W = 160, H = 90, band = 17;  // 550-560 nm
  RenderSettings rs;
  rs.width = W;
  rs.height = H;
  rs.max_depth = 1;  // the reflection alone: what the block reflects is the sky (below)
  rs.seed = 3;
  const Camera& cam = base.camera;
  const glm::dvec3 eye(cam.position);

  // the block's front face: the two triangles facing the camera most directly
  const std::vector<uint32_t> block = triangles_of(base, "N-SF66_lead_crystal");
  ASSERT_EQ(block.size(), 12u);
  glm::dvec3 n_face(0.0);
  double best = -1.0;
  for (uint32_t t : block) {
    const auto& v = base.triangles[t].v;
    const glm::dvec3 a = base.positions[v[0]], b = base.positions[v[1]], c = base.positions[v[2]];
    const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    const double f = glm::dot(n, glm::normalize(eye - (a + b + c) / 3.0));
    if (f > best) best = f, n_face = n;
  }
  std::vector<uint32_t> face;
  for (uint32_t t : block) {
    const auto& v = base.triangles[t].v;
    const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(base.positions[v[1]]) - glm::dvec3(base.positions[v[0]]),
                                                   glm::dvec3(base.positions[v[2]]) - glm::dvec3(base.positions[v[0]])));
    if (glm::dot(n, n_face) > 0.9999) face.push_back(t);
  }
  ASSERT_EQ(face.size(), 2u);

  // pixels whose whole footprint sees the face above the spheres' tops (so nothing stands in
  // front of it, and its reflection, which travels nearly horizontally, sees only the sky)
  const Sellmeier glass = named_glass("N-SF66");
  const Spectrum& sky = *base.environment;
  struct Pixel {
    int index;
    double pred_h, pred_v, theta;
  };
  std::vector<Pixel> pixels;
  for (int py = 0; py < H; ++py)
    for (int px = 0; px < W; ++px) {
      bool inside = true;
      for (double cx : {0.02, 0.98})
        for (double cy : {0.02, 0.98}) {
          const glm::dvec3 d = pixel_ray(cam, W, H, px + cx, py + cy);
          const double t = hit_any(base, face, eye, d);
          inside = inside && t > 0 && (eye + t * d).y > 0.68;
        }
      if (!inside) continue;
      const glm::dvec3 d = pixel_ray(cam, W, H, px + 0.5, py + 0.5);
      const double cos_i = -glm::dot(d, n_face);
      const glm::dvec3 s = glm::normalize(glm::cross(d, n_face));
      glm::dvec3 hx = glm::dvec3(cam.right) - glm::dot(glm::dvec3(cam.right), d) * d;
      glm::dvec3 vx = glm::dvec3(cam.up) - glm::dot(glm::dvec3(cam.up), d) * d;
      const double ch = glm::dot(glm::normalize(hx), s), cv = glm::dot(glm::normalize(vx), s);
      // through an ideal linear polariser at angle φ to s: ½ L (Rs cos²φ + Rp sin²φ),
      // band-averaged over 550-560 nm
      double ph = 0.0, pv = 0.0;
      for (int k = 0; k < 20; ++k) {
        const double l = 550.25 + 0.5 * k;
        double Rs, Rp;
        fresnel(cos_i, glass.ior(l), &Rs, &Rp);
        ph += 0.5 * sky(l) * (Rs * ch * ch + Rp * (1 - ch * ch)) / 20.0;
        pv += 0.5 * sky(l) * (Rs * cv * cv + Rp * (1 - cv * cv)) / 20.0;
      }
      pixels.push_back({py * W + px, ph, pv, std::acos(cos_i)});
    }
  ASSERT_GT(pixels.size(), 100u) << "too few pixels on the block's face";
  double theta_mean = 0.0;
  for (const Pixel& p : pixels) theta_mean += p.theta / pixels.size();
  // the scene's promise: seen well below Brewster's angle (62.5° for n = 1.92)
  EXPECT_LT(theta_mean * 180.0 / 3.14159265358979, 50.0);
  EXPECT_GT(theta_mean * 180.0 / 3.14159265358979, 30.0);

  double rendered[2] = {0, 0}, predicted[2] = {0, 0};
  for (int which = 0; which < 2; ++which) {
    Scene s = base;
    CameraFilter f;
    f.type = MaterialType::kPolarizer;
    f.angle_rad = which == 0 ? 0.0 : 0.5 * 3.14159265358979;
    s.camera.filters = {f};
    const FilmImage img = render(s, rs, 16);
    std::vector<double> diff;
    for (const Pixel& p : pixels) {
      const double got = img.s0[(size_t)p.index * img.bands.count() + band];
      const double want = which == 0 ? p.pred_h : p.pred_v;
      diff.push_back(got - want);
      rendered[which] += got / pixels.size();
      predicted[which] += want / pixels.size();
    }
    const RegionEstimate e = region_estimate(diff);
    EXPECT_NEAR(e.mean, 0.0, 3 * e.se + 1e-6 * predicted[which])
        << (which == 0 ? "horizontal" : "vertical") << " polariser: rendered " << rendered[which] << ", Fresnel "
        << predicted[which];
  }
  // the images differ as the seed's do: the vertical polariser passes the s-polarised
  // reflection (the plane of incidence is nearly horizontal), the horizontal one blocks it
  EXPECT_GT(rendered[1], 2.0 * rendered[0]);
  std::cout << "  [fig4] block face at " << theta_mean * 180.0 / 3.14159265358979 << " deg: H/V rendered "
            << rendered[0] / rendered[1] << ", Fresnel " << predicted[0] / predicted[1] << " (" << pixels.size()
            << " pixels)\n";
}

TEST(Fig4, FloorFluorescesUnderTheBlacklightWhichItselfIsNearlyInvisible) {
  LoadOptions lo;
  lo.default_aspect = 16.0f / 9.0f;
  const Scene uv = load_gltf(kScenes / "fig4_blacklight.gltf", lo);
  const Scene d65 = load_gltf(kScenes / "fig4.gltf", lo);
  const int W = 96, H = 54;
  RenderSettings rs;
  rs.width = W;
  rs.height = H;
  rs.max_depth = 4;
  rs.seed = 5;
  const FilmImage on = render(uv, rs, 8), off = render(uv, rs, 8, false), day = render(d65, rs, 4);
  const int nb = on.bands.count();

  // the floor: pixels whose centre ray meets it first (nothing else is in front of the
  // bottom rows but the block and spheres, which the test avoids by distance)
  const std::vector<uint32_t> floor = triangles_of(uv, "cerise_floor"), panel = triangles_of(uv, "blacklight_panel");
  ASSERT_EQ(floor.size(), 2u);
  ASSERT_EQ(panel.size(), 2u);
  std::vector<uint32_t> others;
  for (uint32_t t = 0; t < uv.triangles.size(); ++t)
    if (uv.materials[uv.triangles[t].material].name != "cerise_floor") others.push_back(t);
  const glm::dvec3 eye(uv.camera.position);
  double red_on = 0.0, red_off = 0.0;
  int floor_pixels = 0;
  for (int py = H - 10; py < H; ++py)
    for (int px = 0; px < W; px += 3) {
      const glm::dvec3 d = pixel_ray(uv.camera, W, H, px + 0.5, py + 0.5);
      const double tf = hit_any(uv, floor, eye, d), to = hit_any(uv, others, eye, d);
      if (!(tf > 0) || (to > 0 && to < tf)) continue;
      ++floor_pixels;
      for (int b = 22; b < 30; ++b) {  // 600-680 nm: the cerise emission, none of the tube's light
        red_on += on.s0[(size_t)(py * W + px) * nb + b];
        red_off += off.s0[(size_t)(py * W + px) * nb + b];
      }
    }
  ASSERT_GT(floor_pixels, 50);
  EXPECT_GT(red_on, 0.0);
  // what the floor sends back at 600-680 nm is re-emitted UV: without fluorescence it is
  // only the tube's weak visible lines reflected
  EXPECT_GT(red_on, 5.0 * red_off) << "on " << red_on << " off " << red_off;

  // the panels seen directly: luminance per unit radiant radiance, blacklight vs D65
  auto efficacy = [&](const FilmImage& img, const Spectrum& spectrum, double radiance) {
    double y = 0.0;
    int n = 0;
    for (int py = 0; py < H; ++py)
      for (int px = 0; px < W; ++px) {
        const glm::dvec3 d = pixel_ray(uv.camera, W, H, px + 0.5, py + 0.5);
        bool all = true;
        for (double cx : {0.05, 0.95})
          for (double cy : {0.05, 0.95}) all = all && hit_any(uv, panel, eye, pixel_ray(uv.camera, W, H, px + cx, py + cy)) > 0;
        (void)d;
        if (!all) continue;
        y += img.xyz[(size_t)(py * W + px) * 3 + 1];
        ++n;
      }
    double radiant = 0.0;  // ∫ L dλ over the spectrum table's range
    for (double l = 300.5; l < 830; l += 1.0) radiant += radiance * spectrum(l);
    EXPECT_GT(n, 20);
    return y / n / radiant;
  };
  const double e_uv = efficacy(on, named_spectrum("blacklight"), 40.0);
  const double e_d65 = efficacy(day, named_spectrum("D65"), 10.0);
  // what the spectra say: Y / ∫ L = ∫ s ȳ / (∫ ȳ ∫ s); the rendered panels carry only
  // wavelength-sampling noise (a few per cent at these settings)
  auto expected = [](const Spectrum& sp) {
    const CieObserver& cie = cie1931();
    double sy = 0.0, s1 = 0.0;
    for (double l = 300.5; l < 830; l += 1.0) {
      sy += sp(l) * cie.y(l);
      s1 += sp(l);
    }
    return sy / cie.y_integral / s1;
  };
  EXPECT_NEAR(e_uv, expected(named_spectrum("blacklight")), 0.1 * expected(named_spectrum("blacklight")));
  EXPECT_NEAR(e_d65, expected(named_spectrum("D65")), 0.1 * expected(named_spectrum("D65")));
  EXPECT_GT(e_uv, 0.0);  // its violet mercury lines are not nothing ...
  EXPECT_LT(e_uv, 0.01 * e_d65) << "blacklight " << e_uv << " D65 " << e_d65;  // ... but nearly
  std::cout << "  [fig4] luminous efficacy blacklight / D65: " << e_uv / e_d65 << "; floor 600-680 nm with/without "
            << "fluorescence: " << red_on / std::max(red_off, 1e-30) << "\n";
}

}  // namespace
}  // namespace stokes
