#include "device/program.h"

#include <chrono>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/paths.h"

namespace stokes {
namespace fs = std::filesystem;

std::string ProgramOptions::build_options() const {
  // -cl-fast-relaxed-math is not used: the traversal relies on IEEE inf/NaN behaviour.
  std::ostringstream s;
  s << "-cl-std=CL1.2 -cl-mad-enable";
  for (const auto& [name, value] : defines) {
    s << " -D" << name;
    if (!value.empty()) s << "=" << value;
  }
  return s.str();
}

namespace {

void append_source(const fs::path& file, const std::vector<fs::path>& dirs,
                   std::set<fs::path>& seen, std::ostringstream& out) {
  const fs::path canonical = fs::weakly_canonical(file);
  if (!seen.insert(canonical).second) return;  // every header once
  std::istringstream in(read_text_file(file));
  std::string line;
  int line_no = 0;
  out << "#line 1\n";
  while (std::getline(in, line)) {
    ++line_no;
    size_t p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
      size_t q1 = line.find('"', p);
      size_t q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
      if (q2 == std::string::npos)
        throw InputError(file.string() + ":" + std::to_string(line_no) +
                         ": only #include \"file\" is supported in kernel sources");
      const std::string name = line.substr(q1 + 1, q2 - q1 - 1);
      fs::path found;
      std::vector<fs::path> search{file.parent_path()};
      search.insert(search.end(), dirs.begin(), dirs.end());
      for (const auto& d : search)
        if (fs::is_regular_file(d / name)) {
          found = d / name;
          break;
        }
      if (found.empty())
        throw InputError(file.string() + ":" + std::to_string(line_no) + ": cannot find included file '" +
                         name + "'");
      append_source(found, dirs, seen, out);
      out << "#line " << line_no + 1 << "\n";
      continue;
    }
    out << line << "\n";
  }
}

}  // namespace

std::string assemble_kernel_source(const fs::path& file, const std::vector<fs::path>& include_dirs) {
  std::vector<fs::path> dirs = include_dirs;
  dirs.push_back(kernel_dir());
  std::set<fs::path> seen;
  std::ostringstream out;
  append_source(file, dirs, seen, out);
  return out.str();
}

BuiltProgram build_program(ComputeDevice& device, const fs::path& file, const ProgramOptions& options) {
  const fs::path path = file.is_absolute() ? file : kernel_dir() / file;
  const std::string source = assemble_kernel_source(path, options.include_dirs);
  const std::string flags = options.build_options();
  BuiltProgram built;
  built.file = path.filename().string();
  try {
    built.program = cl::Program(device.context(), source);
  } catch (const cl::Error& e) {
    throw DeviceError("cannot create the OpenCL program " + built.file + ": " + cl_error_name(e.err()));
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    built.program.build(std::vector<cl::Device>{device.info().device}, flags.c_str());
  } catch (const cl::BuildError& e) {
    // PoCL fails a build it cannot cache as if the compiler had rejected the source
    const std::string cache = kernel_cache_problem(device.info());
    if (!cache.empty()) throw DeviceError("cannot build " + built.file + " on '" + device.info().name + "': " + cache);
    std::string log;
    for (const auto& [dev, text] : e.getBuildLog()) log += text;
    throw DeviceError("the OpenCL compiler of '" + device.info().name + "' rejected " + built.file + " (" +
                      flags + "):\n" + log);
  } catch (const cl::Error& e) {
    const std::string cache = kernel_cache_problem(device.info());
    if (!cache.empty()) throw DeviceError("cannot build " + built.file + " on '" + device.info().name + "': " + cache);
    std::string log = built.program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device.info().device);
    throw DeviceError("building " + built.file + " on '" + device.info().name + "' failed: " +
                      cl_error_name(e.err()) + "\n" + log);
  }
  built.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return built;
}

cl::Kernel make_kernel(const BuiltProgram& program, const std::string& name) {
  try {
    return cl::Kernel(program.program, name.c_str());
  } catch (const cl::Error& e) {
    throw DeviceError("program " + program.file + " has no kernel '" + name + "': " + cl_error_name(e.err()));
  }
}

}  // namespace stokes
