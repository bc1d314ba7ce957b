#pragma once
// Reading back the CSV files chaintune wrote (history.csv, worst_runs.csv, a trajectory), for
// the figures `chaintune report` redraws from a folder, and the check of such a file.

#include <string>
#include <vector>

namespace chaintune::io {

// The columns of a CSV file chaintune wrote (a header, then numbers; an empty or non-numeric
// cell is NaN), by name; the text of column `text_column` is kept apart in `text`. A column the
// file lacks (a hand-edited folder given to `chaintune report`) reads as NaN in every row; a
// file that cannot be read has no columns.
struct CsvColumns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::vector<std::string> text;
  std::vector<double> missing;  // the rows' count of NaN
  [[nodiscard]] const std::vector<double>& operator[](const std::string& name) const;
};
[[nodiscard]] CsvColumns read_csv_columns(const std::string& path, const std::string& text_column = "");

// A CSV file chaintune wrote, checked before it is drawn: every row has the header's cells, and
// every cell outside the `text` columns is empty or a finite number. Throws InputError naming
// the file, row and column; an absent file passes (it gives no figure).
void check_csv(const std::string& path, const std::vector<std::string>& text);

}  // namespace chaintune::io
