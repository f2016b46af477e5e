# Writes a C++ file defining doppel::FUNCTION() (default: default_config_toml) with the text of IN.
if(NOT DEFINED FUNCTION)
  set(FUNCTION default_config_toml)
endif()
file(READ "${IN}" text)
set(delim "doppel_toml")
file(WRITE "${OUT}" "// Generated from ${IN}; do not edit.\n#include <string_view>\nnamespace doppel {\nstd::string_view ${FUNCTION}() {\n  return R\"${delim}(${text})${delim}\";\n}\n}  // namespace doppel\n")
