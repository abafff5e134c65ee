// Reading and writing CSV, with errors that name the file, the line and the column.
//
// CsvReader streams a file row by row (a detections file of an hour of video has millions of
// rows). It accepts a header row (quoted or not), comma-separated fields, optional double quotes
// around a field, CRLF or LF line ends and a UTF-8 byte-order mark. Blank lines are skipped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ilme {

class CsvReader {
 public:
  // Opens the file and reads its header row. Throws InputError if it is missing, unreadable or
  // empty.
  explicit CsvReader(std::filesystem::path path);
  // Reads CSV text held in memory (an entry of a zip archive); `name` stands for the file in
  // messages ("recording.zip/Accelerometer.csv"). Throws InputError if the text has no header.
  CsvReader(std::string name, std::string text);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  // Index of a header column, or nullopt.
  std::optional<std::size_t> column(std::string_view name) const;
  // Index of a header column; throws InputError listing the columns the file has.
  std::size_t requireColumn(std::string_view name) const;
  // Throws InputError unless the header is exactly `expected` (in order).
  void requireHeader(const std::vector<std::string>& expected) const;

  // Reads the next data row; false at the end of the file. Throws InputError if the row's field
  // count differs from the header's.
  bool next();
  // The 1-based line number of the current row (for messages).
  std::int64_t lineNumber() const { return line_number_; }
  std::size_t fieldCount() const { return fields_.size(); }
  std::string_view field(std::size_t column) const { return fields_.at(column); }
  bool isEmpty(std::size_t column) const { return fields_.at(column).empty(); }

  // The field as a finite number / integer; throws InputError naming file, line, column and text
  // (NaN and infinities are errors).
  double number(std::size_t column) const;
  std::int64_t integer(std::size_t column) const;

  // "file.csv:12: " for messages about the current row.
  std::string where() const;
  [[noreturn]] void fail(const std::string& message) const;

 private:
  bool readRecord(std::vector<std::string>& fields);

  void readHeader();

  std::filesystem::path path_;
  std::unique_ptr<std::istream> in_;
  std::vector<std::string> header_;
  std::vector<std::string> fields_;
  std::string line_;
  std::int64_t line_number_ = 0;
};

// Shortest text that reads back to exactly the same double ("0.1", "1e-07", "12").
std::string formatNumber(double value);
// Fixed notation with at most `decimals` digits after the point, trailing zeros dropped.
std::string formatFixed(double value, int decimals);

// Splits one CSV line (no quotes handling beyond stripping surrounding double quotes).
std::vector<std::string> splitCsvLine(std::string_view line);

}  // namespace ilme
