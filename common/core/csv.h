// Strict reader for the numeric tables of the F1TENTH track format and the golden files:
// '#' comment lines, CRLF or LF endings, one delimiter (',' or ';'), spaces around fields
// allowed. Every error names the file and line.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gtos {

struct NumericTable {
  std::filesystem::path path;
  std::size_t columns = 0;
  std::vector<double> values;     // row-major, rows() * columns
  std::vector<int> line_numbers;  // 1-based source line of each row
  std::vector<std::string> header;  // column names (CsvOptions::header_row), else empty

  // The index of the named column; throws gtos::Error naming the file when the header has no
  // such column, or has it twice.
  std::size_t Column(std::string_view name) const;
  bool HasColumn(std::string_view name) const;

  std::size_t rows() const { return columns == 0 ? 0 : values.size() / columns; }
  double at(std::size_t row, std::size_t col) const { return values[row * columns + col]; }
};

struct CsvOptions {
  char delimiter = ',';
  std::size_t expected_columns = 0;  // 0: take the first data row's count, require it after
  bool header_row = false;           // first non-comment line is a header (skipped)
  bool require_finite = true;        // NaN/inf is an error
};

// Throws gtos::Error("<file>:<line>: ...") on a missing file, a wrong column count, a field that
// is not a number, a non-finite value, or no data rows.
NumericTable ReadNumericCsv(const std::filesystem::path& path, const CsvOptions& options);

// Parses one double in full (no trailing characters). Returns false on failure.
bool ParseDouble(std::string_view text, double* out);
// The text of a double with 17 significant digits ("%.17g"): ParseDouble reads it back bit for
// bit. The one formatter of every file and message that must not round a value (configs, CSVs).
std::string FormatExact(double x);

// Whole file as a string; throws gtos::Error naming the file when it cannot be read.
std::string ReadFileText(const std::filesystem::path& path);

}  // namespace gtos
