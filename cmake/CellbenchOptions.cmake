# Project-wide compile options, applied through the interface target cellbench::options that every
# cellbench target links privately.
add_library(cellbench_options INTERFACE)
add_library(cellbench::options ALIAS cellbench_options)

target_compile_options(cellbench_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                   -Wno-sign-conversion)
if(CELLBENCH_WERROR)
  target_compile_options(cellbench_options INTERFACE -Werror)
endif()

if(CELLBENCH_SANITIZE)
  target_compile_options(cellbench_options INTERFACE -fsanitize=address,undefined
                                                     -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(cellbench_options INTERFACE -fsanitize=address,undefined)
endif()

# libFuzzer build (clang only): the code under test gets coverage instrumentation and ASan+UBSan;
# the fuzz targets link the fuzzer runtime themselves (tests/fuzz/CMakeLists.txt).
if(CELLBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CELLBENCH_FUZZ needs clang (cmake --preset fuzz)")
  endif()
  target_compile_options(cellbench_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                     -fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()

# Adds a static library for one top-level folder with the alias cellbench::<name>.
# Public headers live in <folder>/include/cellbench/<name>/.
function(cellbench_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(cellbench_${name} STATIC ${ARG_SOURCES})
  add_library(cellbench::${name} ALIAS cellbench_${name})
  target_include_directories(cellbench_${name} PUBLIC
                             $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(cellbench_${name} PUBLIC ${ARG_PUBLIC_DEPS}
                        PRIVATE cellbench::options ${ARG_PRIVATE_DEPS})
  set_target_properties(cellbench_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# GCC 12 reports false -Wmaybe-uninitialized warnings inside libstdc++'s std::regex at -O1 with the
# sanitizers; only the translation units that use <regex> get the warning turned off.
function(cellbench_regex_sources)
  if(CELLBENCH_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                                PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
  endif()
endfunction()
