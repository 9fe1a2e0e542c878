#pragma once
// Text renderings of decoded values: YAML-like for people, JSON for tools, CSV for export.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/introspection/value.hpp"

namespace edgeflight::introspection {

struct TextOptions {
  bool full = false;                   // print every byte of octet sequences
  std::size_t inline_bytes_max = 16;   // shorter byte blobs are printed as a list
  int indent = 2;
};

// YAML-like, one field per line; long byte blobs as "<N bytes, crc32 0x........>".
std::string to_text(const Value& value, const TextOptions& options = {});

// One-line JSON, complete: numbers exact (float32 as its exact double value), 64-bit integers as
// integer literals, enums by name (number when unknown), bytes as number arrays, NaN/Inf as null.
std::string to_json(const Value& value);

// CSV columns of a struct type, derived from the type (stable whatever the data): nested structs and
// fixed arrays are expanded with dots ("v_B_m_s.0", "a.b"); sequences and strings are one column
// (sequences as JSON lists, octet blobs as hex).
std::vector<std::string> csv_columns(const TypeRegistry& registry, std::string_view type_name);
// Cells of one decoded value of `type_name`, exactly one per csv_columns entry (empty where the
// value lacks a field). Unescaped: pass them to csv_line.
std::vector<std::string> csv_cells(const TypeRegistry& registry, std::string_view type_name, const Value& value);
// Joins cells into one CSV line (RFC 4180 quoting), no line terminator.
std::string csv_line(const std::vector<std::string>& cells);

std::uint32_t crc32(std::span<const std::uint8_t> data);

// `s` as a JSON string literal, quotes included (control characters escaped).
std::string json_quote(std::string_view s);
// Shortest text that reads back as the same number (float32 as float, float64 as double).
std::string format_number(const Value& scalar);

}  // namespace edgeflight::introspection
