// GCC 12 at -O3 reports -Warray-bounds inside std::map's node allocation for the JSON this file
// parses (nlohmann::json's object type with JSON_DIAGNOSTICS): a known false positive of the
// middle end, no array is indexed. Silenced for this file, before its headers, so that the
// instantiations it makes are covered (docs/testing.md).
#pragma GCC diagnostic ignored "-Warray-bounds"

#include "results_json.h"

#include <filesystem>
#include <fstream>
#include <vector>

namespace chaintune::io::detail {

using nlohmann::json;

json read_json_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError({path, 0, "report"}, "a JSON file chaintune wrote", "a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, "report"}, "a JSON file chaintune wrote", "no such file");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError({path, 0, "report"}, "a JSON file chaintune wrote", e.what());
  }
}

InputError results_error(const std::string& path, const json::exception& e) {
  std::string why = e.what();
  if (why.rfind("[json.exception.", 0) == 0) why = why.substr(why.find("] ") + 2);
  std::string key = "report";
  // With JSON_DIAGNOSTICS the message starts with the JSON pointer of the value read:
  // "(/certificate) key 'bound' not found" names the file's key path certificate.bound.
  if (why.rfind("(/", 0) == 0 && why.find(") ") != std::string::npos) {
    const std::string pointer = why.substr(1, why.find(") ") - 1);
    why = why.substr(why.find(") ") + 2);
    key.clear();
    for (std::size_t at = 1; at <= pointer.size();) {
      const std::size_t end = std::min(pointer.find('/', at), pointer.size());
      // The pointer's escapes: ~1 is '/', ~0 is '~'.
      std::string part;
      for (std::size_t i = at; i < end; ++i) {
        if (pointer[i] == '~' && i + 1 < end && (pointer[i + 1] == '0' || pointer[i + 1] == '1')) {
          part.push_back(pointer[i + 1] == '1' ? '/' : '~');
          ++i;
        } else {
          part.push_back(pointer[i]);
        }
      }
      key.append(key.empty() ? "" : ".").append(part);
      at = end + 1;
    }
  }
  // "key 'scenarios' not found": the missing key ends the path.
  if (why.rfind("key '", 0) == 0 && why.find("' not found") != std::string::npos) {
    if (key == "report") key.clear();
    key.append(key.empty() ? "" : ".").append(why.substr(5, why.find("' not found") - 5));
  }
  if (key.empty()) key = "report";
  return InputError({path, 0, key}, "the keys and types chaintune writes there", why);
}

}  // namespace chaintune::io::detail
