#include "spectra/csv.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "common/error.h"
#include "common/input_file.h"
#include "common/paths.h"

namespace stokes::detail {

namespace {

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  if (line.find(',') != std::string::npos) {
    size_t start = 0;
    for (;;) {
      size_t comma = line.find(',', start);
      out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos
                                                                        : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    std::istringstream ss(line);
    std::string f;
    while (ss >> f) out.push_back(f);
  }
  return out;
}

}  // namespace

bool parse_double(const std::string& text, double& out) {
  std::string t = trim(text);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) return false;
  if (!std::isfinite(v)) return false;  // also rejects "nan", "inf" and overflow
  out = v;
  return true;
}

std::string CsvTable::where(const CsvRow& row) const {
  return path.string() + ":" + std::to_string(row.line) + ": ";
}

int CsvTable::find_column(const std::vector<std::string>& names) const {
  for (size_t i = 0; i < header.size(); ++i) {
    std::string h = lower(header[i]);
    for (const std::string& n : names)
      if (h == lower(n)) return static_cast<int>(i);
  }
  return -1;
}

double CsvTable::number(const CsvRow& row, int column) const {
  // Messages give the line and the column, never the file's text (docs/scene-format.md,
  // "Limits and hostile input": a scene may point at any readable file).
  const std::string name = quote_text && column >= 0 && static_cast<size_t>(column) < header.size()
                               ? " ('" + printable_token(header[static_cast<size_t>(column)]) + "')"
                               : std::string();
  if (column < 0 || static_cast<size_t>(column) >= row.fields.size())
    throw InputError(where(row) + "expected at least " + std::to_string(column + 1) + " fields for field " +
                     std::to_string(column + 1) + name + ", found " + std::to_string(row.fields.size()));
  double v = 0;
  if (!parse_double(row.fields[static_cast<size_t>(column)], v))
    throw InputError(where(row) + "field " + std::to_string(column + 1) + name +
                     " is not a finite number" +
                     (quote_text ? ": '" + printable_token(row.fields[static_cast<size_t>(column)]) + "'"
                                 : std::string(" (expected a decimal number)")));
  return v;
}

CsvTable read_csv_table(const std::filesystem::path& path, bool quote_text) {
  CsvTable table;
  table.path = path;
  table.quote_text = quote_text;
  const std::string text = read_text_file(path);
  size_t pos = 0;
  int line_no = 0;
  bool first = true;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 byte-order mark
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    ++line_no;
    line = trim(line);  // also drops a trailing '\r'
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields = split_fields(line);
    if (first) {
      first = false;
      bool any_number = false;
      double dummy;
      for (const std::string& f : fields) any_number = any_number || parse_double(f, dummy);
      if (!any_number) {
        table.header = std::move(fields);
        continue;
      }
    }
    table.rows.push_back(CsvRow{line_no, std::move(fields)});
  }
  if (table.rows.empty()) throw InputError(path.string() + ": no data rows");
  return table;
}

}  // namespace stokes::detail
