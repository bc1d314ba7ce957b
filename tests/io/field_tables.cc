// Rewrites the key tables of docs/study-file.md from the field lists (io::field_tables): the
// table after each "<!-- fields NAME -->" line is replaced by the generated one. The fields test
// checks that the committed page is what this writes.
//   build/tests/field_tables docs/study-file.md

#include <fstream>
#include <iostream>
#include <sstream>

#include "chaintune/io/study_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: field_tables docs/study-file.md\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string docs = ss.str();
  for (const chaintune::io::FieldTable& t : chaintune::io::field_tables()) {
    const std::string marker = "<!-- fields " + t.name + " -->\n";
    const auto at = docs.find(marker);
    if (at == std::string::npos) {
      std::cerr << argv[1] << ": no line '" << marker.substr(0, marker.size() - 1) << "'\n";
      return 1;
    }
    const auto begin = at + marker.size();
    auto end = begin;
    while (end < docs.size() && docs[end] == '|') end = docs.find('\n', end) + 1;  // the old table's rows
    docs.replace(begin, end - begin, t.markdown);
  }
  std::ofstream(argv[1]) << docs;
  return 0;
}
