#pragma once
// CDR v1 (XCDR1 plain, as fastcdr 1.0 writes it) decoder and encoder driven by the type model.
// Payloads include the 4-byte encapsulation header (00 01 00 00 = little endian, 00 00 00 00 =
// big endian); alignment is measured from after that header. Decoding never throws and never
// reads past the buffer: malformed input gives ok == false and a message.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/introspection/value.hpp"

namespace edgeflight::introspection {

struct DecodeResult {
  bool ok = false;
  Value value;
  std::string error;          // set when !ok
  std::size_t consumed = 0;   // bytes used incl. header; trailing padding is allowed
};

DecodeResult decode_cdr(const TypeRegistry& registry, std::string_view type_name,
                        std::span<const std::uint8_t> payload);

enum class Endian : std::uint8_t { kLittle, kBig };

// Encodes `value` (struct of `type_name`) into `out` (cleared first), with the header.
// Integers accept any numeric kind within range; enums accept kEnum (name wins) or numbers.
bool encode_cdr(const TypeRegistry& registry, std::string_view type_name, const Value& value,
                std::vector<std::uint8_t>& out, std::string& error, Endian endian = Endian::kLittle);

}  // namespace edgeflight::introspection
