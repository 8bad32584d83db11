# tests/fuzz: libFuzzer targets for the byte-level parsers (docs/testing.md, "Fuzzing").
#
# Two builds use this folder:
#  - the fuzz preset (CELLBENCH_FUZZ=ON, clang): the top-level CMakeLists.txt adds only this
#    folder. It compiles just the parser sources the targets exercise into small libraries with
#    -fsanitize=fuzzer-no-link,address,undefined, and links each target with
#    -fsanitize=fuzzer,address,undefined. No tests, benchmarks, daemon or simulators.
#  - every other build (gcc, from tests/CMakeLists.txt): each target is linked with replay_main.cpp
#    against the real libraries and ctest replays its seed corpus (<target>_corpus), so the
#    corpus and the targets' invariants stay exercised by the normal suite.
set(FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

find_package(nlohmann_json 3.10 REQUIRED)

if(CELLBENCH_FUZZ)
  find_package(pugixml REQUIRED)
  set(KUKA ${PROJECT_SOURCE_DIR}/drivers/kuka)
  set(TRACKER ${PROJECT_SOURCE_DIR}/drivers/tracker)
  set(DAEMON ${PROJECT_SOURCE_DIR}/daemon)

  # The parser sources only (keep in step with the sources of cellbench::kuka, ::tracker, ::daemon
  # these files need; a missing one shows as a link error of the fuzz build).
  add_library(fuzz_kuka STATIC ${KUKA}/src/rsi_parser.cpp ${KUKA}/src/xml_record_splitter.cpp
                               ${KUKA}/src/eki_messages.cpp)
  target_include_directories(fuzz_kuka PUBLIC ${KUKA}/include)
  target_link_libraries(fuzz_kuka PRIVATE cellbench::options pugixml::pugixml)

  add_library(fuzz_tracker STATIC ${TRACKER}/src/crc16.cpp ${TRACKER}/src/ascii_reply.cpp
                                  ${TRACKER}/src/tx_reply_parser.cpp
                                  ${TRACKER}/src/bx_reply_parser.cpp
                                  ${TRACKER}/src/reply_framer.cpp ${TRACKER}/src/ndi_command.cpp)
  target_include_directories(fuzz_tracker PUBLIC ${TRACKER}/include)
  target_link_libraries(fuzz_tracker PRIVATE cellbench::options)

  set(CELLBENCH_SIM_JSON_FILE ${PROJECT_SOURCE_DIR}/config/sim.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CELLBENCH_SIM_JSON_FILE})
  file(READ ${CELLBENCH_SIM_JSON_FILE} CELLBENCH_SIM_JSON)
  configure_file(${DAEMON}/src/embedded_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
                 @ONLY)
  add_library(fuzz_daemon STATIC ${DAEMON}/src/line_framer.cpp ${DAEMON}/src/json_rpc_dispatcher.cpp
                                 ${DAEMON}/src/method_registry.cpp ${DAEMON}/src/config_loader.cpp
                                 ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp)
  target_include_directories(fuzz_daemon PUBLIC ${DAEMON}/include)
  target_link_libraries(fuzz_daemon PUBLIC nlohmann_json::nlohmann_json
                                    PRIVATE cellbench::options)

  set(KUKA_LIB fuzz_kuka)
  set(TRACKER_LIB fuzz_tracker)
  set(DAEMON_LIB fuzz_daemon)
  add_custom_target(fuzz_targets)
else()
  set(KUKA_LIB cellbench::kuka)
  set(TRACKER_LIB cellbench::tracker)
  set(DAEMON_LIB cellbench::daemon)
endif()

# cellbench_add_fuzzer(<name> LIBS ...): <name>.cpp defines LLVMFuzzerTestOneInput; its seed
# corpus is corpus/<name>/, its dictionary <name>.dict (optional).
function(cellbench_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  if(CELLBENCH_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(fuzz_targets ${name})
  else()
    add_executable(${name} ${name}.cpp replay_main.cpp)
    add_test(NAME ${name}_corpus COMMAND ${name} ${FUZZ_DIR}/corpus/${name})
    set_tests_properties(${name}_corpus PROPERTIES TIMEOUT 120)
  endif()
  target_include_directories(${name} PRIVATE ${FUZZ_DIR})
  target_link_libraries(${name} PRIVATE cellbench::options ${ARG_LIBS})
endfunction()

cellbench_add_fuzzer(fuzz_rsi_parser LIBS ${KUKA_LIB})
cellbench_add_fuzzer(fuzz_eki_stream LIBS ${KUKA_LIB})
cellbench_add_fuzzer(fuzz_tx_reply LIBS ${TRACKER_LIB})
cellbench_add_fuzzer(fuzz_bx_reply LIBS ${TRACKER_LIB})
cellbench_add_fuzzer(fuzz_reply_framer LIBS ${TRACKER_LIB})
cellbench_add_fuzzer(fuzz_line_framer LIBS ${DAEMON_LIB})
cellbench_add_fuzzer(fuzz_json_rpc LIBS ${DAEMON_LIB} nlohmann_json::nlohmann_json)
target_include_directories(fuzz_json_rpc PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)  # rpc_params.hpp
cellbench_add_fuzzer(fuzz_config LIBS ${DAEMON_LIB} nlohmann_json::nlohmann_json)
