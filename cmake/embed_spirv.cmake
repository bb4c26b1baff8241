# Turns a SPIR-V binary into a C source with its words, at build time (no checked-in binaries):
#   cmake -DIN=x.spv -DOUT=x.c -DNAME=ss_spv_x -P embed_spirv.cmake
# SPIR-V is a stream of little-endian 32-bit words; a uint32_t array keeps the 4-byte alignment
# vkCreateShaderModule needs.
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n)
math(EXPR words "${n} / 8")
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," body "${hex}")
string(REGEX REPLACE "(([^,]*,){8})" "\\1\n    " body "${body}")
file(WRITE "${OUT}" "/* Generated from ${IN} by cmake/embed_spirv.cmake: do not edit. */\n"
  "#include <stddef.h>\n#include <stdint.h>\n\n"
  "extern const uint32_t ${NAME}[];\nextern const size_t ${NAME}_words;\n"
  "const uint32_t ${NAME}[] = {\n    ${body}\n};\nconst size_t ${NAME}_words = ${words};\n")
