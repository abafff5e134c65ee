// A folder of per-sensor CSVs, as Sensor Logger and phyphox export them, read as
// `ilme head FOLDER` reads it. The input holds up to six files separated by "=====" lines; each
// starts with a line naming it (Accelerometer.csv, Gravity.csv, ...: the names both apps use, so
// mutations of the names reach the classification by name too).
#include <algorithm>
#include <cctype>

#include "fuzz_support.hpp"
#include "ilme/sensors/readers.hpp"

namespace {

// The part's first line as a plain file name (letters, digits, space, '.', '_', '-').
std::string fileName(std::string_view& part, std::size_t index) {
  const std::size_t end = part.find('\n');
  std::string name(part.substr(0, std::min<std::size_t>(end, 40)));
  part.remove_prefix(end == std::string_view::npos ? part.size() : end + 1);
  name.erase(std::remove_if(name.begin(), name.end(),
                            [](char c) {
                              return !std::isalnum(static_cast<unsigned char>(c)) && c != ' ' &&
                                     c != '.' && c != '_' && c != '-';
                            }),
             name.end());
  if (name.empty() || name[0] == '.') name = "file" + std::to_string(index) + ".csv";
  return name;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = ilme::fuzz::scratch() / "recording";
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
  std::filesystem::create_directories(folder);
  auto parts = ilme::fuzz::splitParts(data, size, 6);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string name = fileName(parts[i], i);
    ilme::fuzz::writeFile("recording/" + name, parts[i]);
  }
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::readSensors({folder}, {}); });
  return 0;
}
