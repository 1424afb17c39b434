// Device choice, the kernel program builder (include resolution, -D options, errors)
// and the camera-ray generation stage.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "common/paths.h"
#include "device/program.h"
#include "kernels/shared/path_state.h"
#include "render/path_pool.h"
#include "render/traversal_stages.h"
#include "support/device_fixture.h"
#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("stokes-test-" + name + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(DeviceChoice, DefaultIndexAndNameSubstringPickTheSameDevice) {
  auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  DeviceInfo def = select_device("");
  DeviceInfo by_index = select_device(std::to_string(def.index));
  EXPECT_EQ(def.name, by_index.name);
  std::string part = def.name.substr(0, std::min<size_t>(6, def.name.size()));
  for (auto& c : part) c = (char)std::toupper((unsigned char)c);  // matching ignores case
  EXPECT_EQ(select_device(part).name, devices[select_device(part).index].name);
  for (const auto& d : devices) {
    EXPECT_GT(d.compute_units, 0u);
    EXPECT_GT(d.global_memory, 0u);
    EXPECT_NE(d.opencl_c_version.find("OpenCL C"), std::string::npos);
  }
}

TEST(DeviceChoice, UnknownDeviceIsADeviceErrorListingTheDevices) {
  try {
    select_device("no-such-device-anywhere");
    FAIL() << "expected a DeviceError";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-device-anywhere"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[0]"), std::string::npos);
    EXPECT_EQ(e.exit_status(), 2);
  }
  EXPECT_THROW(select_device("999"), DeviceError);
}

TEST(DeviceChoice, NoOpenCLPlatformIsOneSentenceAndExitStatus2) {
  // An ICD loader pointed at an empty vendor directory sees no platform at all.
  fs::path empty = temp_dir("no-icd");
  auto r = test::run_command("OCL_ICD_VENDORS=" + empty.string() + " " + test::stokes_cli() + " devices");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("stokes: error: no OpenCL platform found"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("-1001"), std::string::npos) << "no raw OpenCL error numbers: " << r.output;
}

TEST(DevicesCommand, ListsEveryDeviceWithItsProperties) {
  auto r = test::run_command(test::stokes_cli() + " devices");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& d : list_devices()) EXPECT_NE(r.output.find(d.name), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("compute units"), std::string::npos);
  EXPECT_NE(r.output.find("GiB global memory"), std::string::npos);
  EXPECT_NE(r.output.find("OpenCL C"), std::string::npos);
}

TEST(KernelSource, IncludesAreResolvedOnceEachAndMissingOnesNamed) {
  fs::path d = temp_dir("includes");
  std::ofstream(d / "a.h") << "#ifndef A\n#define A\nint a_fn(void);\n#endif\n";
  std::ofstream(d / "b.h") << "#include \"a.h\"\nint b_fn(void);\n";
  std::ofstream(d / "main.cl") << "#include \"a.h\"\n#include \"b.h\"\nkernel void k(global int* x) { *x = 1; }\n";
  std::string src = assemble_kernel_source(d / "main.cl");
  EXPECT_EQ(src.find("a_fn"), src.rfind("a_fn")) << "a.h pasted twice";
  EXPECT_NE(src.find("b_fn"), std::string::npos);
  std::ofstream(d / "bad.cl") << "\n#include \"missing.h\"\n";
  try {
    assemble_kernel_source(d / "bad.cl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.cl:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.h"), std::string::npos) << e.what();
  }
}

TEST(KernelBuild, DefinesReachTheKernelAndCompileErrorsCarryTheLog) {
  fs::path d = temp_dir("build");
  std::ofstream(d / "value.cl") << "kernel void value(global int* out) { out[0] = VALUE * 2; }\n";
  ComputeDevice& dev = test::test_device();
  ProgramOptions opt;
  opt.defines["VALUE"] = "21";
  BuiltProgram p = build_program(dev, d / "value.cl", opt);
  cl::Kernel k = make_kernel(p, "value");
  cl::Buffer out = dev.buffer(sizeof(cl_int), "out");
  k.setArg(0, out);
  dev.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(1));
  EXPECT_EQ(dev.download<cl_int>(out, 1, "out")[0], 42);
  EXPECT_THROW(make_kernel(p, "nope"), DeviceError);

  std::ofstream(d / "broken.cl") << "kernel void broken(global int* out) { out[0] = undeclared_name; }\n";
  try {
    build_program(dev, d / "broken.cl");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.cl"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("undeclared_name"), std::string::npos) << e.what();
  }
}

TEST(DeviceMemory, AnImpossibleAllocationIsADeviceErrorNotACrash) {
  ComputeDevice& dev = test::test_device();
  try {
    dev.buffer(dev.info().max_allocation + (size_t(1) << 30), "a test buffer");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("out of device memory"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("a test buffer"), std::string::npos) << e.what();
  }
}

TEST(GenerateStage, CameraRaysCoverTheFieldOfViewWithAWavelengthBatchEach) {
  ComputeDevice& dev = test::test_device();
  Scene scene;  // no geometry needed
  Bvh bvh = build_bvh(scene.positions, scene.triangles);
  SceneBuffers sb = upload_scene(dev, scene, bvh);
  const int w = 64, h = 32;
  PathPool pool(dev, w * h * 2, 8);
  TraversalStages st(dev, sb, pool);
  Camera cam;
  cam.yfov = 1.0f;
  // sample 1 of every pixel into slots 0 .. w·h−1 (in slot order, from pixel 0 on)
  st.generate(cam, w, h, 0, w * h, 1, 5);
  st.sync();
  auto d = dev.download<cl_float4>(pool.ray_d, w * h, "dirs");
  auto px = dev.download<cl_uint>(pool.path_pixel, w * h, "pixels");
  auto smp = dev.download<cl_uint>(pool.path_sample, w * h, "samples");
  auto lam = dev.download<cl_float>(pool.path_lambda, pool.size * 8, "lambda");
  const float tx = std::tan(0.5f) * (float)w / h, ty = std::tan(0.5f);
  for (int i = 0; i < w * h; ++i) {
    EXPECT_EQ(px[i], (cl_uint)i);
    EXPECT_EQ(smp[i], 1u);
    const float len = std::sqrt(d[i].s[0] * d[i].s[0] + d[i].s[1] * d[i].s[1] + d[i].s[2] * d[i].s[2]);
    ASSERT_NEAR(len, 1.0f, 1e-5f);
    ASSERT_LT(d[i].s[2], 0.0f);  // looks down -Z
    // pixel (x, y) maps into its own cell of the image plane at z = -1
    const int x = i % w, y = (i % (w * h)) / w;
    const float sx = (-d[i].s[0] / d[i].s[2] / tx + 1.0f) * 0.5f * w;
    const float sy = (1.0f - (-d[i].s[1] / d[i].s[2]) / ty) * 0.5f * h;
    ASSERT_GE(sx, x - 1e-3f);
    ASSERT_LE(sx, x + 1 + 1e-3f);
    ASSERT_GE(sy, y - 1e-3f);
    ASSERT_LE(sy, y + 1 + 1e-3f);
    // a batch of increasing wavelengths inside the sensor range (their strata are
    // tested with the wavelength sampler itself, in sampling_test)
    for (int k = 0; k < 8; ++k) {
      const float l = lam[i * 8 + k];  // path-major lanes (kernels/path_args.h, LANE)
      ASSERT_GE(l, 360.0f);
      ASSERT_LE(l, 830.0f);
      if (k > 0) ASSERT_GT(l, lam[i * 8 + k - 1]);
    }
  }
}

}  // namespace
}  // namespace stokes
