// The CSV target reader: the samples as written, and its errors naming the file, line and key.

#include "chaintune/io/target_csv.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "chaintune/core/error.h"

namespace chaintune::io {
namespace {

class CsvTargetTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                               ("chaintune_csv_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST_F(CsvTargetTest, ReadsTheSamplesAsWritten) {
  const auto p = write("ok.csv", "\xEF\xBB\xBF# a comment\nt, x1r ,x2r\n0,1,2\n\n0.5,1.5e0,-2\n");
  const model::TargetSamples s = read_target_csv(p, "target.file");
  EXPECT_EQ(s.file, p);
  EXPECT_EQ(s.t, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(s.x1r, (std::vector<double>{1.0, 1.5}));
  EXPECT_EQ(s.x2r, (std::vector<double>{2.0, -2.0}));
}

void expect_csv_error(const std::string& path, const std::string& fragment) {
  try {
    (void)load_csv_target(path, 0.0, "target.file");
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("target.file"), std::string::npos) << e.what();
  }
}

TEST_F(CsvTargetTest, RejectsNonMonotoneTimeWithFileAndLine) {
  std::string csv = "t,x1r,x2r\n";
  for (int i = 0; i < 20; ++i) csv += std::to_string(i == 7 ? 5 : i) + ",0,0\n";
  const auto p = write("bad.csv", csv);
  expect_csv_error(p, p + ":9: target.file: expected strictly increasing time");
}

TEST_F(CsvTargetTest, RejectsNanHeaderMissingFileAndTooFewSamples) {
  expect_csv_error(write("nan.csv", "t,x1r,x2r\n0,0,0\n1,nan,0\n"), "nan.csv:3:");
  expect_csv_error(write("hdr.csv", "time,x,y\n0,0,0\n"), "expected header 't,x1r,x2r'");
  expect_csv_error((dir_ / "missing.csv").string(), "no such file");
  expect_csv_error(write("few.csv", "t,x1r,x2r\n0,0,0\n1,1,1\n"), "expected at least 12 samples");
}

}  // namespace
}  // namespace chaintune::io
