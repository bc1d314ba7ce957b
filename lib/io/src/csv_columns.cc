#include "chaintune/io/csv_columns.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "chaintune/core/error.h"

namespace chaintune::io {

const std::vector<double>& CsvColumns::operator[](const std::string& name) const {
  for (std::size_t j = 0; j < names.size(); ++j)
    if (names[j] == name) return columns[j];
  return missing;
}

CsvColumns read_csv_columns(const std::string& path, const std::string& text_column) {
  CsvColumns c;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return c;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) c.names.push_back(name);
  c.columns.resize(c.names.size());
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (std::size_t j = 0; j < c.names.size(); ++j) {
      if (!std::getline(row, cell, ',')) cell.clear();
      if (c.names[j] == text_column) c.text.push_back(cell);
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      c.columns[j].push_back(!cell.empty() && end == cell.c_str() + cell.size() ? x : NAN);
    }
    c.missing.push_back(NAN);
  }
  if (!text_column.empty() && c.text.size() != c.missing.size()) c.text.assign(c.missing.size(), "");
  return c;
}

void check_csv(const std::string& path, const std::vector<std::string>& text) {
  std::ifstream in(path);
  if (!in) return;  // an absent file gives no figure from it
  std::string line;
  if (!std::getline(in, line)) throw InputError({path, 1, "header"}, "the header chaintune writes", "nothing");
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  }
  for (int row = 2; std::getline(in, line); ++row) {
    std::vector<std::string> cells;
    std::stringstream r(line);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() != header.size())
      throw InputError({path, row, "row"}, std::to_string(header.size()) + " cells, as the header",
                       std::to_string(cells.size()));
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (cells[j].empty() || std::find(text.begin(), text.end(), header[j]) != text.end()) continue;
      double v = 0.0;
      const auto res = std::from_chars(cells[j].data(), cells[j].data() + cells[j].size(), v);
      if (res.ec != std::errc() || res.ptr != cells[j].data() + cells[j].size() || !std::isfinite(v))
        throw InputError({path, row, header[j]}, "a finite number", "'" + cells[j] + "'");
    }
  }
}

}  // namespace chaintune::io
