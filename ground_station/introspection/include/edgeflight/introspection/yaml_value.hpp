#pragma once
// A value of an IDL struct type from YAML or JSON text (JSON is YAML), typed and checked against
// the type model field by field, so that a tool can build any topic's sample from a command line
// and encode it with encode_cdr. The result has every field of the type: fields not given take
// their zero value (0, false, "", empty sequence, zero-filled array, the enum's first enumerator).
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/introspection/value.hpp"

namespace edgeflight::introspection {

struct YamlValueResult {
  bool ok = false;
  Value value;                       // struct of the requested type, complete (when ok)
  std::string error;                 // "<field path>: <problem>" (path as in "v_B_m_s[1]"), when !ok
  std::vector<std::string> given;    // top-level fields the text set, in the text's order
};

// Checks: unknown field, wrong kind (a quoted "1" is a string, not a number), integer out of the
// field's range, string or sequence over its bound, array of the wrong length, enumerator name not
// in the enum, non-finite floats (EdgeFlight never publishes NaN). Never throws.
YamlValueResult value_from_yaml(const TypeRegistry& registry, std::string_view type_name, std::string_view text);

// The value of `type_name` with every field at its zero value.
Value zero_value(const TypeRegistry& registry, std::string_view type_name);

}  // namespace edgeflight::introspection
