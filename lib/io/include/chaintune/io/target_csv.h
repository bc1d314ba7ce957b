#pragma once
// A recorded target trajectory as a CSV file (t,x1r,x2r): the reader of the study's
// `target.file`; the model fits the samples (model::fit_csv_target).

#include <string>

#include "chaintune/model/target.h"

namespace chaintune::io {

// The samples of `path`. Throws InputError (naming `key_path` and the file line) on a missing
// file or a folder, a bad header or number, or non-monotone time.
[[nodiscard]] model::TargetSamples read_target_csv(const std::string& path, const std::string& key_path);

// read_target_csv, then model::fit_csv_target.
[[nodiscard]] model::CsvTarget load_csv_target(const std::string& path, double knot_spacing,
                                               const std::string& key_path);

}  // namespace chaintune::io
