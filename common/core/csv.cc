#include "common/core/csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/core/error.h"
#include "common/core/file.h"

namespace gtos {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool ParseDouble(std::string_view text, double* out) {
  text = Trim(text);
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, *out);
  return ec == std::errc() && ptr == end;
}

std::string FormatExact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

std::string ReadFileText(const std::filesystem::path& path) {
  // Regular files only (a FIFO does not block, a directory is refused), as every input.
  return ReadRegularFile(path, "file", kMaxInputFileBytes);
}

NumericTable ReadNumericCsv(const std::filesystem::path& path, const CsvOptions& options) {
  const std::string text = ReadRegularFile(path, "file", std::size_t{256} << 20);
  NumericTable table;
  table.path = path;
  table.columns = options.expected_columns;
  bool header_pending = options.header_row;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string_view line = Trim(std::string_view(text).substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    if (header_pending) {
      header_pending = false;
      std::size_t start = 0;
      while (true) {
        const std::size_t next = line.find(options.delimiter, start);
        table.header.emplace_back(Trim(line.substr(start, next == std::string_view::npos ? std::string_view::npos
                                                                                           : next - start)));
        if (next == std::string_view::npos) break;
        start = next + 1;
      }
      continue;
    }
    std::size_t count = 0;
    const std::size_t row_start = table.values.size();
    std::size_t field_start = 0;
    while (true) {
      std::size_t next = line.find(options.delimiter, field_start);
      std::string_view field =
          line.substr(field_start, next == std::string_view::npos ? std::string_view::npos
                                                                  : next - field_start);
      double value = 0.0;
      if (!ParseDouble(field, &value)) {
        throw Error(path.string() + ":" + std::to_string(line_no) + ": field " +
                    std::to_string(count + 1) + " '" + std::string(Trim(field)) +
                    "' is not a number (expected '" + std::string(1, options.delimiter) +
                    "'-separated numbers)");
      }
      if (options.require_finite && !std::isfinite(value)) {
        throw Error(path.string() + ":" + std::to_string(line_no) + ": field " +
                    std::to_string(count + 1) + " is not finite (NaN or inf); every value must "
                    "be a finite number");
      }
      table.values.push_back(value);
      ++count;
      if (next == std::string_view::npos) break;
      field_start = next + 1;
    }
    if (table.columns == 0) table.columns = count;
    if (count != table.columns) {
      table.values.resize(row_start);
      throw Error(path.string() + ":" + std::to_string(line_no) + ": expected " +
                  std::to_string(table.columns) + " columns separated by '" +
                  std::string(1, options.delimiter) + "', got " + std::to_string(count));
    }
    table.line_numbers.push_back(line_no);
  }
  if (table.rows() == 0) throw Error(path.string() + ": no data rows");
  if (options.header_row && table.header.size() != table.columns) {
    throw Error(path.string() + ": the header names " + std::to_string(table.header.size()) + " columns, the rows have " +
                std::to_string(table.columns));
  }
  return table;
}

bool NumericTable::HasColumn(std::string_view name) const {
  for (const std::string& h : header) {
    if (h == name) return true;
  }
  return false;
}

std::size_t NumericTable::Column(std::string_view name) const {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c] == name) {
      for (std::size_t d = c + 1; d < header.size(); ++d) {
        if (header[d] == name) throw Error(path.string() + ": column '" + std::string(name) + "' appears twice in the header");
      }
      return c;
    }
  }
  throw Error(path.string() + ": no column '" + std::string(name) + "' in the header");
}

}  // namespace gtos
