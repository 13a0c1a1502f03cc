# cmake -DIN=file -DOUT=header -P embed_text.cmake: writes `inline constexpr const char* kDefaultTask`
# holding the file's text (a raw string literal), so a program carries its default config.
file(READ ${IN} text)
string(FIND "${text}" ")yaml\"" bad)
if(NOT bad EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )yaml\"")
endif()
file(WRITE ${OUT}.tmp "// Generated from ${IN} by apps/shell/embed_text.cmake; do not edit.\n#pragma once\nnamespace shell {\ninline constexpr const char* kDefaultTask = R\"yaml(${text})yaml\";\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
