#include "ilme/model/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "ilme/model/status.hpp"

namespace ilme {

namespace fs = std::filesystem;

namespace {

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += ',';
    out += names[i];
  }
  return out;
}

std::string_view trimSpaces(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

}  // namespace

std::vector<std::string> splitCsvLine(std::string_view line) {
  std::vector<std::string> fields;
  std::string current;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        current += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        current += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back(trimSpaces(current));
      current.clear();
    } else {
      current += c;
    }
  }
  fields.emplace_back(trimSpaces(current));
  return fields;
}

CsvReader::CsvReader(fs::path path) : path_(std::move(path)) {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    throw InputError(path_.string() + ": no such file; check the path");
  }
  if (fs::is_directory(path_, ec)) {
    throw InputError(path_.string() + ": is a folder, not a CSV file");
  }
  auto file = std::make_unique<std::ifstream>(path_, std::ios::binary);
  if (!*file) throw InputError(path_.string() + ": cannot be opened for reading");
  in_ = std::move(file);
  readHeader();
}

CsvReader::CsvReader(std::string name, std::string text)
    : path_(std::move(name)), in_(std::make_unique<std::istringstream>(std::move(text))) {
  readHeader();
}

void CsvReader::readHeader() {
  if (!readRecord(header_))
    throw InputError(path_.string() + ": the file is empty (no header row)");
  if (!header_.empty() && header_[0].rfind("\xEF\xBB\xBF", 0) == 0) header_[0].erase(0, 3);
}

bool CsvReader::readRecord(std::vector<std::string>& fields) {
  while (std::getline(*in_, line_)) {
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (trimSpaces(line_).empty()) continue;
    fields = splitCsvLine(line_);
    return true;
  }
  return false;
}

std::optional<std::size_t> CsvReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvReader::requireColumn(std::string_view name) const {
  if (auto index = column(name)) return *index;
  throw InputError(path_.string() + ": no column '" + std::string(name) +
                   "'; the header has: " + joinNames(header_));
}

void CsvReader::requireHeader(const std::vector<std::string>& expected) const {
  if (header_ != expected) {
    throw InputError(path_.string() + ": the header must be '" + joinNames(expected) +
                     "', but it is '" + joinNames(header_) + "'");
  }
}

bool CsvReader::next() {
  if (!readRecord(fields_)) return false;
  if (fields_.size() != header_.size()) {
    fail("has " + std::to_string(fields_.size()) + " fields, the header has " +
         std::to_string(header_.size()));
  }
  return true;
}

double CsvReader::number(std::size_t column) const {
  const std::string_view text = field(column);
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    fail("column '" + header_[column] + "': '" + std::string(text) + "' is not a number");
  }
  if (!std::isfinite(value)) {
    fail("column '" + header_[column] + "': '" + std::string(text) + "' is not a finite number");
  }
  return value;
}

std::int64_t CsvReader::integer(std::size_t column) const {
  const std::string_view text = field(column);
  std::int64_t value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    fail("column '" + header_[column] + "': '" + std::string(text) + "' is not a whole number");
  }
  return value;
}

std::string CsvReader::where() const {
  return path_.string() + ":" + std::to_string(line_number_) + ": ";
}

void CsvReader::fail(const std::string& message) const { throw InputError(where() + message); }

std::string formatNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string formatFixed(double value, int decimals) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  std::string text(buffer, result.ptr);
  if (text.find('.') != std::string::npos) {
    while (!text.empty() && text.back() == '0') text.pop_back();
    if (!text.empty() && text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

}  // namespace ilme
