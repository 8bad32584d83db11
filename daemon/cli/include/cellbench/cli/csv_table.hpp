#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace cellbench::cli {

/// A CSV input error; the message names the source, the line number and the field.
class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A numeric CSV table with a header row, as engineers export it from a spreadsheet or a logger.
///
/// Rules: the first non-blank, non-comment line is the header; column names are matched
/// case-insensitively with surrounding white space ignored, in any order; extra columns are kept
/// and may be ignored by the caller. Blank lines and `#` comments (whole-line or trailing) are
/// skipped; CRLF line ends are accepted. Fields are separated by commas, without quoting (the
/// tables are numeric). Every row must have as many fields as the header.
class CsvTable {
 public:
  /// Reads the whole stream; `source_name` (a file name) prefixes every error message.
  static CsvTable parse(std::istream& in, std::string source_name);
  /// Reads a file; throws CsvError if it cannot be opened.
  static CsvTable read_file(const std::string& path);

  [[nodiscard]] const std::vector<std::string>& header() const { return header_; }
  [[nodiscard]] std::size_t row_count() const { return rows_.size(); }
  /// The 1-based line number of data row `row` in the source.
  [[nodiscard]] std::size_t line_of(std::size_t row) const { return rows_.at(row).line; }
  [[nodiscard]] std::optional<std::size_t> find_column(std::string_view name) const;
  /// Like find_column, but throws CsvError naming the missing column.
  [[nodiscard]] std::size_t require_column(std::string_view name) const;
  /// The field as a finite double; throws CsvError with line number and column name otherwise.
  [[nodiscard]] double number(std::size_t row, std::size_t column) const;
  [[nodiscard]] const std::string& text(std::size_t row, std::size_t column) const;
  [[nodiscard]] const std::string& source_name() const { return source_; }

 private:
  struct Row {
    std::size_t line = 0;
    std::vector<std::string> fields;
  };
  std::string source_;
  std::vector<std::string> header_;
  std::vector<Row> rows_;
};

}  // namespace cellbench::cli
