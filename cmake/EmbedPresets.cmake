# cmake -DOUT=<file.cc> -DPRESET_DIR=<configs> -P EmbedPresets.cmake
# Writes the presets into a C++ file so the binary needs no data files at run time.
file(GLOB _presets "${PRESET_DIR}/*.json")
list(SORT _presets)
set(_src "// Generated from configs/*.json by cmake/EmbedPresets.cmake. Do not edit.\n#include <string>\n#include <utility>\n#include <vector>\nnamespace lotus {\nconst std::vector<std::pair<std::string, std::string>>& embedded_presets() {\n  static const std::vector<std::pair<std::string, std::string>> k = {\n")
foreach(_p ${_presets})
  get_filename_component(_name "${_p}" NAME_WE)
  file(READ "${_p}" _text)
  string(APPEND _src "    {\"${_name}\", R\"LOTUSPRESET(${_text})LOTUSPRESET\"},\n")
endforeach()
string(APPEND _src "  };\n  return k;\n}\n}  // namespace lotus\n")
file(WRITE "${OUT}.new" "${_src}")
file(COPY_FILE "${OUT}.new" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.new")
