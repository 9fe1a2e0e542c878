# Writes OUT: a header with each IDL file's text as a raw string, keyed by file stem.
set(body "// Generated from idl/*.idl at build time. Do not edit.\n#pragma once\n#include <array>\n#include <string_view>\nnamespace edgeflight::msg {\nstruct IdlText { std::string_view name; std::string_view text; };\ninline constexpr std::array kIdlTexts{\n")
foreach(idl ${IDLS})
  get_filename_component(stem ${idl} NAME_WE)
  file(READ ${idl} text)
  string(APPEND body "  IdlText{\"${stem}\", R\"EFIDL(${text})EFIDL\"},\n")
endforeach()
string(APPEND body "};\n}  // namespace edgeflight::msg\n")
file(WRITE ${OUT} "${body}")
