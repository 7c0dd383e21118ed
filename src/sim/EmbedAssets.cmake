# cmake -DOUT=<file.cc> -DASSET_DIR=<assets> -P EmbedAssets.cmake
# Writes every assets/**/*.xml into a C++ file, so the binary needs no data files at run time
# (LOTUS_ASSETS=<dir> still overrides them at run time, for editing scenes without rebuilding).
file(GLOB_RECURSE _assets RELATIVE "${ASSET_DIR}" "${ASSET_DIR}/*.xml")
list(SORT _assets)
set(_src "// Generated from assets/ by src/sim/EmbedAssets.cmake. Do not edit.\n#include <string>\n#include <utility>\n#include <vector>\nnamespace lotus::sim {\nconst std::vector<std::pair<std::string, std::string>>& embedded_assets() {\n  static const std::vector<std::pair<std::string, std::string>> k = {\n")
foreach(_a ${_assets})
  file(READ "${ASSET_DIR}/${_a}" _text)
  string(APPEND _src "    {\"${_a}\", R\"LOTUSASSET(${_text})LOTUSASSET\"},\n")
endforeach()
string(APPEND _src "  };\n  return k;\n}\n}  // namespace lotus::sim\n")
file(WRITE "${OUT}.new" "${_src}")
file(COPY_FILE "${OUT}.new" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.new")
