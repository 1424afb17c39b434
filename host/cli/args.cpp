#include "cli/args.h"

#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdlib>

#include "common/error.h"

namespace stokes::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
           const std::set<std::string>& flags, const std::set<std::string>& repeatable) {
  for (size_t i = 0; i < argv.size(); ++i) {
    std::string a = argv[i];
    if (a.size() < 2 || a[0] != '-' || (a.size() > 1 && std::isdigit((unsigned char)a[1]))) {
      positional_.push_back(a);
      continue;
    }
    std::string name = a, inline_value;
    bool has_inline = false;
    if (size_t eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
      name = a.substr(0, eq);
      inline_value = a.substr(eq + 1);
      has_inline = true;
    }
    if (flags.count(name)) {
      if (has_inline) throw UsageError("option " + name + " takes no value");
      flags_.insert(name);
    } else if (value_options.count(name)) {
      std::string v;
      if (has_inline) {
        v = inline_value;
      } else {
        if (i + 1 >= argv.size()) throw UsageError("option " + name + " needs a value");
        v = argv[++i];
      }
      auto& slot = values_[name];
      if (!slot.empty() && !repeatable.count(name)) throw UsageError("option " + name + " given twice");
      slot.push_back(v);
    } else {
      throw UsageError("unknown option '" + a + "' (see --help)");
    }
  }
}

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::values(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::string_or(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

long Args::integer_or(const std::string& name, long fallback, long lo, long hi) const {
  auto v = value(name);
  if (!v) return fallback;
  errno = 0;
  char* end = nullptr;
  long x = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end || errno)
    throw UsageError("option " + name + " wants an integer, got '" + *v + "'");
  if (x < lo || x > hi)
    throw UsageError("option " + name + " must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got " + *v);
  return x;
}

double Args::number_or(const std::string& name, double fallback) const {
  auto v = value(name);
  if (!v) return fallback;
  char* end = nullptr;
  double x = std::strtod(v->c_str(), &end);
  if (v->empty() || *end || !std::isfinite(x))
    throw UsageError("option " + name + " wants a finite number, got '" + *v + "'");
  return x;
}

// --res WxH (args.h).
void parse_resolution(const std::string& s, int* w, int* h) {
  long a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%ld%c%ld%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--res wants WIDTHxHEIGHT (e.g. 640x480), got '" + s + "'");
  if (a <= 0 || b <= 0 || a > 32768 || b > 32768)
    throw UsageError("--res: width and height must lie in [1, 32768], got '" + s + "'");
  *w = (int)a;
  *h = (int)b;
}

}  // namespace stokes::cli
