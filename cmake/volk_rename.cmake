# volk defines one global function pointer per Vulkan command, named like the command itself
# (vkCreateInstance ...). In a static splitsum linked into an engine that links the Vulkan loader,
# those data symbols would take the place of the loader's functions. This header renames them
# to ss_volk_vk*, included before volk.h in every file that sees it (src/gpu/vk.h):
#   cmake -DIN=/usr/include/volk.h -DOUT=ss_volk_rename.h -P volk_rename.cmake
file(STRINGS "${IN}" lines REGEX "^extern PFN_vk[A-Za-z0-9_]+ vk[A-Za-z0-9_]+;")
set(text "/* Generated from ${IN} by cmake/volk_rename.cmake: do not edit. */\n#ifndef SS_VOLK_RENAME_H\n#define SS_VOLK_RENAME_H\n")
foreach(l ${lines})
  string(REGEX REPLACE "^extern PFN_vk[A-Za-z0-9_]+ (vk[A-Za-z0-9_]+);.*" "\\1" name "${l}")
  string(APPEND text "#define ${name} ss_volk_${name}\n")
endforeach()
# volk's own entry points too: an engine may link its own volk.
file(STRINGS "${IN}" entries REGEX "^[A-Za-z].* volk[A-Za-z]+\\(")
foreach(l ${entries})
  string(REGEX REPLACE "^[A-Za-z].* (volk[A-Za-z]+)\\(.*" "\\1" name "${l}")
  string(APPEND text "#define ${name} ss_${name}\n")
endforeach()
string(APPEND text "#endif\n")
file(WRITE "${OUT}" "${text}")
