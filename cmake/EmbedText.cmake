# cmake -DINPUT=file -DOUTPUT=header.hpp -DNAME=kName -P EmbedText.cmake
# Writes a header holding INPUT's text as one C++ raw string literal `NAME` (the viewer's script,
# kept in its own .js file so that it is linted and unit-tested as JavaScript).
file(READ ${INPUT} content)
set(delimiter "FRUITCOVER_EMBED")
string(FIND "${content}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} holds the raw string's end marker )${delimiter}\"")
endif()
file(WRITE ${OUTPUT}.tmp "#pragma once\n// Generated from ${INPUT} by cmake/EmbedText.cmake; edit that file.\n"
                         "inline constexpr const char* ${NAME} = R\"${delimiter}(${content})${delimiter}\";\n")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
