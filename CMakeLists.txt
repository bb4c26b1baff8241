cmake_minimum_required(VERSION 3.20)
project(splitsum VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPLITSUM_WERROR "Treat warnings as errors" ON)
option(SPLITSUM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPLITSUM_TESTS "Build the tests" ON)
option(SPLITSUM_BENCH "Build the benchmarks" ON)
option(SPLITSUM_FUZZ "Build libFuzzer targets (clang only)" OFF)

# POSIX + M_PI under strict C11.
add_compile_definitions(_DEFAULT_SOURCE)
include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(OPENEXRCORE REQUIRED IMPORTED_TARGET OpenEXR)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
find_library(OPENEXRCORE_LIBRARY NAMES OpenEXRCore-3_1 OpenEXRCore REQUIRED)
find_library(M_LIBRARY m)
pkg_check_modules(PNG REQUIRED libpng)

set(SS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(SPLITSUM_WERROR)
  list(APPEND SS_WARNINGS -Werror)
endif()
if(SPLITSUM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The pipeline, one folder per stage: core -> io -> filter / lut / sh -> metrics.
file(GLOB SS_LIB_SOURCES CONFIGURE_DEPENDS
  src/core/*.c src/io/*.c src/filter/*.c src/lut/*.c src/sh/*.c src/metrics/*.c src/render/*.c src/brdf/*.c src/lookup/*.c)
# The fast filter's table cache is keyed by a hash of the sources that build its tables.
file(GLOB SS_TABLE_SOURCES CONFIGURE_DEPENDS src/core/*.c src/core/*.h src/filter/*.c src/filter/*.h)
list(SORT SS_TABLE_SOURCES)
set(SS_FAST_CACHE_KEY_H ${CMAKE_CURRENT_BINARY_DIR}/generated/fast_cache_key.h)
add_custom_command(OUTPUT ${SS_FAST_CACHE_KEY_H}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${SS_TABLE_SOURCES}" -DOUT=${SS_FAST_CACHE_KEY_H}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/fast_cache_key.cmake
  DEPENDS ${SS_TABLE_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/fast_cache_key.cmake VERBATIM)
# The sources compile once (position-independent) into an object library; the static `splitsum`
# (the CLI, tests, tools, find_package consumers) and the shared `splitsum_shared`
# (libsplitsum.so, for ctypes / FFI callers such as python/splitsum) are both made from it.
add_library(splitsum_obj OBJECT ${SS_LIB_SOURCES} ${SS_FAST_CACHE_KEY_H})
# Its 8-lane sqrtf becomes one instruction only when sqrtf need not set errno (the library never
# reads errno); its 8-lane helpers are static inline, so the AVX-argument ABI note does not apply.
set_source_files_properties(src/filter/fast_pyramid.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-Wno-psabi")
target_include_directories(splitsum_obj
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated ${STB_INCLUDE_DIR}
          ${OPENEXRCORE_INCLUDE_DIRS} ${PNG_INCLUDE_DIRS})
target_compile_options(splitsum_obj PRIVATE ${SS_WARNINGS})
target_compile_definitions(splitsum_obj PRIVATE SPLITSUM_VERSION="${PROJECT_VERSION}")
set_target_properties(splitsum_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(SS_GPU_LINKS "")
# ---- the GPU backend (gpu.h, docs/gpu.md): Vulkan compute through volk, loaded at run time ----
find_path(VOLK_INCLUDE_DIR volk.h)
find_program(GLSLANG_VALIDATOR glslangValidator)
if(VOLK_INCLUDE_DIR AND GLSLANG_VALIDATOR AND EXISTS ${VOLK_INCLUDE_DIR}/volk.c)
  set(SPLITSUM_GPU_DEFAULT ON)
else()
  set(SPLITSUM_GPU_DEFAULT OFF)
endif()
option(SPLITSUM_GPU "Build the Vulkan backend (needs volk.h/volk.c and glslangValidator)" ${SPLITSUM_GPU_DEFAULT})
if(SPLITSUM_GPU)
  set(SS_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
  file(MAKE_DIRECTORY ${SS_GEN})
  # volk's global names renamed (cmake/volk_rename.cmake says why).
  add_custom_command(OUTPUT ${SS_GEN}/ss_volk_rename.h
    COMMAND ${CMAKE_COMMAND} -DIN=${VOLK_INCLUDE_DIR}/volk.h -DOUT=${SS_GEN}/ss_volk_rename.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/volk_rename.cmake
    DEPENDS ${VOLK_INCLUDE_DIR}/volk.h ${CMAKE_CURRENT_SOURCE_DIR}/cmake/volk_rename.cmake)
  set(SS_GPU_GENERATED ${SS_GEN}/ss_volk_rename.h)
  # The shaders: GLSL -> SPIR-V (glslangValidator -V) -> a C array in the library.
  file(GLOB SS_GPU_SHADERS CONFIGURE_DEPENDS src/gpu/shaders/*.comp)
  file(GLOB SS_GPU_INCLUDES CONFIGURE_DEPENDS src/gpu/shaders/*.glsl)
  foreach(shader ${SS_GPU_SHADERS})
    get_filename_component(sname ${shader} NAME_WE)
    add_custom_command(OUTPUT ${SS_GEN}/${sname}.spv.c
      COMMAND ${GLSLANG_VALIDATOR} -V --quiet -o ${SS_GEN}/${sname}.spv ${shader}
      COMMAND ${CMAKE_COMMAND} -DIN=${SS_GEN}/${sname}.spv -DOUT=${SS_GEN}/${sname}.spv.c -DNAME=ss_spv_${sname}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_spirv.cmake
      DEPENDS ${shader} ${SS_GPU_INCLUDES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_spirv.cmake)
    list(APPEND SS_GPU_GENERATED ${SS_GEN}/${sname}.spv.c)
  endforeach()
  file(GLOB SS_GPU_SOURCES CONFIGURE_DEPENDS src/gpu/*.c)
  list(REMOVE_ITEM SS_GPU_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/gpu/gpu_none.c)
  target_sources(splitsum_obj PRIVATE ${SS_GPU_SOURCES} ${SS_GPU_GENERATED})
  target_include_directories(splitsum_obj PRIVATE ${SS_GEN} ${VOLK_INCLUDE_DIR})
  # volk.c is third-party code, not written for the project's warning flags.
  set_source_files_properties(src/gpu/vk_loader.c PROPERTIES COMPILE_OPTIONS "-w")
  set(SS_GPU_LINKS ${CMAKE_DL_LIBS})
  install(DIRECTORY src/gpu/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/splitsum/shaders/gpu)
else()
  message(STATUS "splitsum: the Vulkan backend is off (SPLITSUM_GPU; it needs volk.h + volk.c and glslangValidator)")
  target_sources(splitsum_obj PRIVATE src/gpu/gpu_none.c src/gpu/gpu_prefilter.c)
endif()

# What both libraries link: stb, OpenEXRCore, libpng (16-bit PNG output; stb_image_write only
# writes 8 bits), threads, libm, and libdl for the Vulkan loader.
function(ss_library_links target)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE ${STB_LIBRARY} ${OPENEXRCORE_LIBRARY} ${PNG_LIBRARIES} Threads::Threads
                        ${SS_GPU_LINKS})
  if(M_LIBRARY)
    target_link_libraries(${target} PUBLIC ${M_LIBRARY})
  endif()
  set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 POSITION_INDEPENDENT_CODE ON)
endfunction()
add_library(splitsum STATIC $<TARGET_OBJECTS:splitsum_obj>)
ss_library_links(splitsum)
# Not in the libFuzzer build: its coverage-instrumented objects belong in the fuzz programs only.
if(NOT SPLITSUM_FUZZ)
  add_library(splitsum_shared SHARED $<TARGET_OBJECTS:splitsum_obj>)
  ss_library_links(splitsum_shared)
  set_target_properties(splitsum_shared PROPERTIES OUTPUT_NAME splitsum)
  set(SS_INSTALLED_LIBS splitsum splitsum_shared)
else()
  set(SS_INSTALLED_LIBS splitsum)
endif()

file(GLOB SS_CLI_SOURCES CONFIGURE_DEPENDS cli/*.c)
add_executable(splitsum_cli ${SS_CLI_SOURCES})
set_target_properties(splitsum_cli PROPERTIES OUTPUT_NAME splitsum)
target_include_directories(splitsum_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_options(splitsum_cli PRIVATE ${SS_WARNINGS})
target_compile_definitions(splitsum_cli PRIVATE SPLITSUM_VERSION="${PROJECT_VERSION}")
target_link_libraries(splitsum_cli PRIVATE splitsum Threads::Threads)

# ---- install: headers, library, CLI, pkg-config, CMake package ----
install(DIRECTORY include/splitsum DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The shader code of the lookups, for engines to build into their own pipelines.
install(DIRECTORY src/lookup/shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/splitsum/shaders)
install(TARGETS ${SS_INSTALLED_LIBS} EXPORT splitsumTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS splitsum_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT splitsumTargets NAMESPACE splitsum:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splitsum)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/splitsumConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/splitsumConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splitsum)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/splitsumConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/splitsumConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/splitsumConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/splitsum)
configure_file(cmake/splitsum.pc.in ${CMAKE_CURRENT_BINARY_DIR}/splitsum.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/splitsum.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- tests: every tests/test_*.c is a program, every tests/test_*.sh a script ----
if(SPLITSUM_TESTS)
  enable_testing()
  set(SS_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Real maps and peer LUTs")
  file(GLOB SS_TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.c)
  foreach(src ${SS_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} tests/testutil.c)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_compile_options(${name} PRIVATE ${SS_WARNINGS})
    target_compile_definitions(${name} PRIVATE SS_SHARED_DATA="${SS_SHARED_DATA}"
      SS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/testtmp" SS_CLI="$<TARGET_FILE:splitsum_cli>"
      SS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_link_libraries(${name} PRIVATE splitsum Threads::Threads)
    if(SPLITSUM_GPU)
      # test_gpu's engine path drives Vulkan through the library's volk (src/gpu/vk.h).
      target_include_directories(${name} PRIVATE ${SS_GEN} ${VOLK_INCLUDE_DIR})
      target_compile_definitions(${name} PRIVATE SS_TEST_HAVE_VK=1)
    endif()
    add_test(NAME ${name} COMMAND ${name})
    # The fast method's table cache (docs/fast.md) of every test's CLI runs: in the build tree.
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
      ENVIRONMENT "SPLITSUM_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/testtmp/cache")
  endforeach()
  file(GLOB SS_TEST_SCRIPTS CONFIGURE_DEPENDS tests/test_*.sh)
  foreach(script ${SS_TEST_SCRIPTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME ${name} COMMAND bash ${script})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
      ENVIRONMENT "SPLITSUM=$<TARGET_FILE:splitsum_cli>;SS_SHARED_DATA=${SS_SHARED_DATA};SS_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};SS_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/testtmp;SS_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR};SPLITSUM_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/testtmp/cache")
  endforeach()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/testtmp)
endif()

# Programs over the library and its internal headers: one per .c file of a folder.
function(ss_add_programs folder)
  file(GLOB sources CONFIGURE_DEPENDS ${folder}/*.c)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    if(name STREQUAL "bench_gpu" AND NOT SPLITSUM_GPU)
      continue() # the Vulkan backend's bench
    endif()
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_options(${name} PRIVATE ${SS_WARNINGS})
    target_link_libraries(${name} PRIVATE splitsum Threads::Threads)
  endforeach()
endfunction()
if(SPLITSUM_BENCH)
  ss_add_programs(bench)
endif()
# Developer tools: tools/fit_lookup regenerates src/lookup/lookup_table.c.
ss_add_programs(tools)

if(SPLITSUM_FUZZ)
  # libFuzzer targets (clang): the library gets coverage instrumentation and the sanitizers.
  target_compile_options(splitsum_obj PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(splitsum INTERFACE -fsanitize=address,undefined)
  file(GLOB SS_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz/fuzz_*.c)
  foreach(src ${SS_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE splitsum Threads::Threads)
  endforeach()
  # ---- h4 (issue 6): the CLI argument fuzzer links the CLI's sources, main() renamed
  # (fuzz/cli_main_renamed.c includes cli/main.c), and the seed-corpus generator. ----
  set(SS_FUZZ_CLI_SOURCES ${SS_CLI_SOURCES})
  list(REMOVE_ITEM SS_FUZZ_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.c)
  target_sources(fuzz_cli_args PRIVATE ${SS_FUZZ_CLI_SOURCES} fuzz/cli_main_renamed.c)
  target_include_directories(fuzz_cli_args PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_compile_definitions(fuzz_cli_args PRIVATE SPLITSUM_VERSION="${PROJECT_VERSION}")
  add_executable(ss_fuzz_seedgen fuzz/seedgen.c)
  target_include_directories(ss_fuzz_seedgen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(ss_fuzz_seedgen PRIVATE ${SS_WARNINGS})
  target_link_libraries(ss_fuzz_seedgen PRIVATE splitsum Threads::Threads)
endif()

# The C example in docs/ is built and run so that it stays correct.
if(SPLITSUM_TESTS)
  add_executable(docs_example docs/example.c)
  target_compile_options(docs_example PRIVATE ${SS_WARNINGS})
  target_link_libraries(docs_example PRIVATE splitsum Threads::Threads)
  add_test(NAME docs_example COMMAND docs_example "" ${CMAKE_CURRENT_BINARY_DIR}/testtmp)
endif()
