// Named spectra, metals and glasses read from data/ (see data/README.md for provenance).
// Every table is read on first use and cached for the life of the process; the caches
// are safe to use from several threads. A failed load caches nothing (the next call
// retries and reports the same error).
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>

#include "common/error.h"
#include "common/input_file.h"
#include "common/paths.h"
#include "spectra/colour.h"
#include "spectra/csv.h"
#include "spectra/spectrum.h"
#include "spectra/reradiation.h"

namespace stokes {

namespace {

const std::vector<std::string> kMetals = {"Au", "Ag", "Cu", "Al", "CuZn"};

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

// A map filled lazily under a mutex. `load` runs with the lock held, so each item is
// read once even when several threads ask for it at the same time.
template <class T>
class LazyCache {
 public:
  template <class Load>
  T get(const std::string& key, Load load) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = items_.find(key);
    if (it == items_.end()) it = items_.emplace(key, load()).first;
    return it->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, T> items_;
};

// A CIE illuminant table (relative power, 100 at 560 nm) scaled to 1 at 560 nm.
Spectrum load_illuminant(const std::string& file) {
  const auto path = data_dir() / file;
  Spectrum s = load_spectrum_csv(path, 1);
  const double v560 = s(560.0);
  if (std::fabs(v560 - 100.0) > 1e-6) {
    std::ostringstream ss;
    ss << path.string() << ": expected a relative power of 100 at 560 nm, found " << v560;
    throw InputError(ss.str());
  }
  return s.scaled(1.0 / v560);
}

Spectrum illuminant(const std::string& name) {
  static LazyCache<Spectrum> cache;
  return cache.get(name, [&] {
    return load_illuminant(name == "D65" ? "d65.csv" : "illuminant_A.csv");
  });
}

ComplexIor load_metal(const std::string& name) {
  const auto path = data_dir() / ("metal_" + name + ".csv");
  detail::CsvTable table = detail::read_csv_table(path);
  int eta_col = 1, k_col = 2;
  if (!table.header.empty()) {
    eta_col = table.find_column({"n", "eta"});
    k_col = table.find_column({"k", "kappa"});
    if (eta_col < 1 || k_col < 1)
      throw InputError(path.string() + ": expected a header row with columns 'n' (or 'eta') "
                       "and 'k' after the wavelength, found '" + join(table.header) + "'");
  }
  std::vector<double> wl, eta, k;
  for (const detail::CsvRow& row : table.rows) {
    const double l = table.number(row, 0);
    const double n = table.number(row, eta_col);
    const double kk = table.number(row, k_col);
    if (!wl.empty() && !(l > wl.back())) {
      std::ostringstream ss;
      ss << table.where(row) << "wavelength " << l << " nm does not increase (previous row has "
         << wl.back() << " nm)";
      throw InputError(ss.str());
    }
    if (!(n > 0) || kk < 0)
      throw InputError(table.where(row) + "expected n > 0 and k >= 0, found n = " +
                       row.fields[eta_col] + ", k = " + row.fields[k_col]);
    wl.push_back(l);
    eta.push_back(n);
    k.push_back(kk);
  }
  if (wl.size() < 2) throw InputError(path.string() + ": needs at least 2 data rows");
  return ComplexIor{Spectrum::tabulated(wl, std::move(eta)),
                    Spectrum::tabulated(std::move(wl), std::move(k))};
}

struct GlassTable {
  std::vector<std::string> names;  // in file order, then aliases
  std::map<std::string, Sellmeier> glasses;
};

GlassTable load_glasses() {
  const auto path = data_dir() / "glass_sellmeier.csv";
  detail::CsvTable table = detail::read_csv_table(path);
  // Columns by header name; without a header, the order name,B1,C1,B2,C2,B3,C3.
  int name_col = 0, b_col[3] = {1, 3, 5}, c_col[3] = {2, 4, 6};
  if (!table.header.empty()) {
    name_col = table.find_column({"glass", "name"});
    for (int i = 0; i < 3; ++i) {
      const std::string d = std::to_string(i + 1);
      b_col[i] = table.find_column({"B" + d});
      c_col[i] = table.find_column({"C" + d + "_um2", "C" + d});
    }
    bool ok = name_col >= 0;
    for (int i = 0; i < 3; ++i) ok = ok && b_col[i] >= 0 && c_col[i] >= 0;
    if (!ok)
      throw InputError(path.string() + ": expected header columns glass, B1, C1_um2, B2, "
                       "C2_um2, B3, C3_um2; found '" + join(table.header) + "'");
  }
  GlassTable out;
  for (const detail::CsvRow& row : table.rows) {
    if (static_cast<size_t>(name_col) >= row.fields.size() || row.fields[name_col].empty())
      throw InputError(table.where(row) + "missing glass name");
    const std::string& name = row.fields[name_col];
    Sellmeier s;
    for (int i = 0; i < 3; ++i) {
      s.B[i] = table.number(row, b_col[i]);
      s.C[i] = table.number(row, c_col[i]);
    }
    if (out.glasses.count(name))
      throw InputError(table.where(row) + "glass '" + name + "' appears twice");
    out.glasses.emplace(name, s);
    out.names.push_back(name);
  }
  // The name the scene format uses for Malitson's fused silica.
  const std::string silica = "fused_silica_Malitson";
  if (out.glasses.count(silica) && !out.glasses.count("fused-silica")) {
    out.glasses.emplace("fused-silica", out.glasses.at(silica));
    out.names.push_back("fused-silica");
  }
  return out;
}

const GlassTable& glasses() {
  static const GlassTable table = load_glasses();
  return table;
}

}  // namespace

// ---- metals -----------------------------------------------------------------------------

std::vector<std::string> named_metal_names() { return kMetals; }

ComplexIor named_metal(const std::string& name) {
  bool known = false;
  for (const std::string& m : kMetals) known = known || m == name;
  if (!known)
    throw InputError("unknown metal '" + printable_token(name) + "'; known metals: " + join(kMetals));
  static LazyCache<ComplexIor> cache;
  return cache.get(name, [&] { return load_metal(name); });
}

// ---- glasses ----------------------------------------------------------------------------

double Sellmeier::ior(double lambda_nm) const {
  const double l2 = (lambda_nm * 1e-3) * (lambda_nm * 1e-3);  // µm²
  double n2 = 1.0;
  for (int i = 0; i < 3; ++i) n2 += B[i] * l2 / (l2 - C[i]);
  return std::sqrt(n2);
}

std::vector<std::string> named_glass_names() { return glasses().names; }

Sellmeier named_glass(const std::string& name) {
  const GlassTable& table = glasses();
  auto it = table.glasses.find(name);
  if (it == table.glasses.end())
    throw InputError("unknown glass '" + printable_token(name) + "'; known glasses: " + join(table.names));
  return it->second;
}

// ---- named spectra ----------------------------------------------------------------------

std::vector<std::string> named_spectrum_names() {
  std::vector<std::string> names = {"D65", "A", "E", "cie1931-x", "cie1931-y", "cie1931-z"};
  for (const std::string& m : kMetals) {
    names.push_back("metal-" + m + "-eta");
    names.push_back("metal-" + m + "-k");
  }
  for (const std::string& l : named_uv_light_names()) names.push_back(l);
  return names;
}

Spectrum named_spectrum(const std::string& name) {
  if (name == "D65" || name == "A") return illuminant(name);
  if (name == "E") return Spectrum::constant(1.0);
  if (name == "cie1931-x") return cie1931().x;
  if (name == "cie1931-y") return cie1931().y;
  if (name == "cie1931-z") return cie1931().z;
  for (const std::string& m : kMetals) {
    if (name == "metal-" + m + "-eta") return named_metal(m).eta;
    if (name == "metal-" + m + "-k") return named_metal(m).k;
  }
  for (const std::string& l : named_uv_light_names())
    if (name == l) return named_uv_light(l);
  throw InputError("unknown spectrum name '" + printable_token(name) +
                   "'; known names: " + join(named_spectrum_names()));
}

}  // namespace stokes
