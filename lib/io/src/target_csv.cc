#include "chaintune/io/target_csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "chaintune/core/error.h"

namespace chaintune::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

model::TargetSamples read_target_csv(const std::string& path, const std::string& key_path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError({path, 0, key_path}, "a readable CSV file t,x1r,x2r", "a folder");
  std::ifstream in(path);
  if (!in) throw InputError({path, 0, key_path}, "a readable CSV file t,x1r,x2r", "no such file");

  model::TargetSamples samples;
  samples.file = path;
  std::vector<double>& t = samples.t;
  std::string line;
  int lineno = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++lineno;
    // A UTF-8 byte order mark (as spreadsheets write) is not part of the header.
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string l = trim(line);
    if (l.empty() || l[0] == '#') continue;
    const auto cells = split_commas(l);
    if (!header_seen) {
      header_seen = true;
      if (cells != std::vector<std::string>{"t", "x1r", "x2r"})
        throw InputError({path, lineno, key_path}, "header 't,x1r,x2r'", "'" + l + "'");
      continue;
    }
    if (cells.size() != 3)
      throw InputError({path, lineno, key_path}, "3 columns t,x1r,x2r",
                       std::to_string(cells.size()) + " columns");
    double v[3];
    for (int i = 0; i < 3; ++i) {
      char* end = nullptr;
      errno = 0;
      v[i] = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v[i]))
        throw InputError({path, lineno, key_path}, "a finite number", "'" + cells[i] + "'");
    }
    if (!t.empty() && !(v[0] > t.back()))
      throw InputError({path, lineno, key_path}, "strictly increasing time (> " +
                           format_number(t.back()) + ")", format_number(v[0]));
    t.push_back(v[0]);
    samples.x1r.push_back(v[1]);
    samples.x2r.push_back(v[2]);
  }
  if (!header_seen) throw InputError({path, 0, key_path}, "header 't,x1r,x2r'", "an empty file");
  return samples;
}

model::CsvTarget load_csv_target(const std::string& path, double knot_spacing, const std::string& key_path) {
  return model::fit_csv_target(read_target_csv(path, key_path), knot_spacing, key_path);
}

}  // namespace chaintune::io
