#include "ef_idl_texts.hpp"
#include "edgeflight/introspection/type_model.hpp"

namespace edgeflight::introspection {

const TypeRegistry& builtin_registry() {
  // Parsed once on first use; the texts are compiled in, so a parse error is a build defect
  // that the unit tests catch.
  static const TypeRegistry registry = make_registry(edgeflight::msg::kIdlTexts);
  return registry;
}

}  // namespace edgeflight::introspection
