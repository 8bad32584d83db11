#include "cellbench/cli/csv_table.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>

namespace cellbench::cli {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

CsvTable CsvTable::parse(std::istream& in, std::string source_name) {
  CsvTable table;
  table.source_ = std::move(source_name);
  std::string raw;
  std::size_t line_no = 0;
  bool have_header = false;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string_view line(raw);
    if (const auto hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    if (trim(line).empty()) continue;
    auto fields = split_fields(line);
    if (!have_header) {
      for (auto& f : fields) {
        if (f.empty()) {
          throw CsvError(table.source_ + ":" + std::to_string(line_no) +
                         ": empty column name in the header");
        }
        f = lower(f);
      }
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (std::find(fields.begin(), fields.begin() + static_cast<std::ptrdiff_t>(i), fields[i]) !=
            fields.begin() + static_cast<std::ptrdiff_t>(i)) {
          throw CsvError(table.source_ + ":" + std::to_string(line_no) + ": column '" + fields[i] +
                         "' appears twice in the header");
        }
      }
      table.header_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw CsvError(table.source_ + ":" + std::to_string(line_no) + ": expected " +
                     std::to_string(table.header_.size()) + " fields as in the header, found " +
                     std::to_string(fields.size()));
    }
    table.rows_.push_back(Row{line_no, std::move(fields)});
  }
  if (!have_header) {
    throw CsvError(table.source_ + ": no header row (the file is empty or only comments)");
  }
  return table;
}

CsvTable CsvTable::read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CsvError(path + ": cannot open the file");
  return parse(in, path);
}

std::optional<std::size_t> CsvTable::find_column(std::string_view name) const {
  const std::string key = lower(std::string(name));
  const auto it = std::find(header_.begin(), header_.end(), key);
  if (it == header_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - header_.begin());
}

std::size_t CsvTable::require_column(std::string_view name) const {
  if (auto c = find_column(name)) return *c;
  throw CsvError(source_ + ": missing column '" + std::string(name) + "' in the header");
}

const std::string& CsvTable::text(std::size_t row, std::size_t column) const {
  return rows_.at(row).fields.at(column);
}

double CsvTable::number(std::size_t row, std::size_t column) const {
  const std::string& f = text(row, column);
  double value = 0.0;
  // std::from_chars is locale-independent (a German locale must not turn "1.5" into 1).
  const char* begin = f.data();
  const char* end = f.data() + f.size();
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (f.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw CsvError(source_ + ":" + std::to_string(line_of(row)) + ": column '" +
                   header_.at(column) + "': '" + f + "' is not a finite number");
  }
  return value;
}

}  // namespace cellbench::cli
