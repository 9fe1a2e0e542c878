#pragma once
// One field of a struct type named by a path ("v_B_m_s[1]", "a.b", "a.b.0"), checked against the
// type model before any sample arrives, so that a tool rejects a typo before it prints anything.
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/introspection/value.hpp"

namespace edgeflight::introspection {

struct FieldPath {
  std::string text;                // as given, for column headers
  std::vector<std::string> steps;  // field names and decimal indexes
};

// False with a one-line reason naming the path (unknown field, index into a non-list, index past a
// fixed array's length, malformed brackets). Indexes into sequences are checked per sample.
bool parse_field_path(const TypeRegistry& registry, std::string_view type_name, std::string_view text,
                      FieldPath& out, std::string& error);

// The selected field of a decoded value: nullptr when the sample lacks it (index past a sequence's
// length). Octet elements come back as unsigned values.
const Value* select_field(const Value& root, const FieldPath& path, Value& scratch);

// One CSV cell (unescaped: pass to csv_line): numbers exact, booleans true/false, enums by name,
// strings as they are, lists and structs as JSON; empty for nullptr.
std::string field_cell(const Value* v);

}  // namespace edgeflight::introspection
