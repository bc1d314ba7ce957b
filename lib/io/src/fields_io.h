#pragma once
// Reading and writing a section through its list of fields (chaintune/core/fields.h): the one
// place where a field's kind becomes a TOML read or a TOML value.

#include <span>

#include <toml++/toml.h>

#include "chaintune/core/fields.h"
#include "toml_reader.h"

namespace chaintune::io {

// `f`'s value in `r` (`fallback` when absent); `size` is the entries of a kNumbers field.
[[nodiscard]] FieldValue read_value(TableReader& r, const FieldSpec& f, const FieldValue& fallback, int size);
// `v` into `t` under f.key (nothing for an optional field without a value).
void write_value(toml::table& t, const FieldSpec& f, const FieldValue& v);

// Every field of `list` from `r` into `o`, whose values are the defaults.
template <typename O>
void read_fields(TableReader& r, std::span<const Field<O>> list, O& o) {
  for (const Field<O>& f : list) {
    FieldValue fallback = f.get(o);
    int size = f.size;
    if (!f.size_like.empty()) {
      size = static_cast<int>(find_field(list, f.size_like)->get(o).x.size());
      if (!std::isnan(f.fill)) fallback.x.assign(static_cast<std::size_t>(size), f.fill);
    }
    f.set(o, read_value(r, f, fallback, size));
  }
}

template <typename O>
void write_fields(toml::table& t, std::span<const Field<O>> list, const O& o) {
  for (const Field<O>& f : list) write_value(t, f, f.get(o));
}

template <typename O>
toml::table fields_table(std::span<const Field<O>> list, const O& o) {
  toml::table t;
  write_fields(t, list, o);
  return t;
}

}  // namespace chaintune::io
