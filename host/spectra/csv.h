#pragma once
// Private to host/spectra: a small reader for the CSV tables of data/.
// '#' comment lines and blank lines are skipped; the first remaining line is a header
// row when none of its fields is a number; every other line is a data row. Fields are
// separated by commas (or, on a line without commas, by white space) and trimmed.
// Errors name the file and the line.
#include <filesystem>
#include <string>
#include <vector>

namespace stokes::detail {

struct CsvRow {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // trimmed
};

struct CsvTable {
  std::filesystem::path path;
  std::vector<std::string> header;  // empty when the file has no header row
  std::vector<CsvRow> rows;
  bool quote_text = true;  // messages may quote a bad field (false: line and field number only)

  // "<path>:<line>: " for messages about one row.
  std::string where(const CsvRow& row) const;
  // Index of the header column whose name (case-insensitive) equals one of `names`, or -1.
  int find_column(const std::vector<std::string>& names) const;
  // Field `column` of `row` as a finite number; throws InputError naming file and line.
  double number(const CsvRow& row, int column) const;
};

// Reads and splits a table; throws InputError when the file cannot be read or holds no
// data rows. Fields are checked when they are read (CsvTable::number).
// `quote_text`: see CsvTable::quote_text. The file must be a regular file of at most 64 MiB.
CsvTable read_csv_table(const std::filesystem::path& path, bool quote_text = true);

// Parses a whole string as a finite double (surrounding blanks allowed); false otherwise.
bool parse_double(const std::string& text, double& out);

}  // namespace stokes::detail
