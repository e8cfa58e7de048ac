# Fuzz targets (docs/design.md "Fuzzing", docs/reliability.md): the frame decoders, a
# VehicleNode fed arbitrary frame sequences, the scenario loader.
#  - Preset `fuzz` (clang, FORMATION_FUZZ=ON): libFuzzer executables fuzz_<name> under
#    ASan + UBSan, and one ctest per target that fuzzes for a fixed number of runs from
#    the committed corpus (corpus/<name>) with a fixed seed; new inputs go to the build
#    tree, never into the corpus.
#  - Every other host preset (GCC): replay_<name>, the same target code run once over
#    the committed corpus (regression: seeds and any input that once failed).
set(FORMATION_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
# Runs of each ctest fuzz run: about 30 s in all on one core (docs/reliability.md).
set(FORMATION_FUZZ_RUNS_codec 200000 CACHE STRING "libFuzzer -runs of the ctest run of fuzz_codec")
set(FORMATION_FUZZ_RUNS_node 20000 CACHE STRING "libFuzzer -runs of the ctest run of fuzz_node")
set(FORMATION_FUZZ_RUNS_scenario 20000 CACHE STRING "libFuzzer -runs of the ctest run of fuzz_scenario")

set(_fuzz_codec_libs formation_core)
set(_fuzz_node_libs formation_vehicle formation_hal_fake formation_world)
set(_fuzz_scenario_libs formation_vehicle formation_scenario)
set(_fuzz_codec_flags "")
set(_fuzz_node_flags "")
set(_fuzz_scenario_flags -dict=${CMAKE_CURRENT_SOURCE_DIR}/scenario.dict)

foreach(t codec node scenario)
  if(FORMATION_FUZZ)
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe replay_${t})
    add_executable(${exe} fuzz_${t}.cpp replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE ${_fuzz_${t}_libs} formation_host_warnings)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")
  if(FORMATION_FUZZ)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${t})
    add_test(NAME ${exe}
      COMMAND /bin/sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec \"$0\" -runs=${FORMATION_FUZZ_RUNS_${t}} -seed=1 -max_len=4096 -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 ${_fuzz_${t}_flags} '${work}' '${FORMATION_FUZZ_CORPUS}/${t}'"
              $<TARGET_FILE:${exe}>)
    set_tests_properties(${exe} PROPERTIES LABELS "fuzz" TIMEOUT 600)
  else()
    add_test(NAME ${exe} COMMAND ${exe} ${FORMATION_FUZZ_CORPUS}/${t})
    set_tests_properties(${exe} PROPERTIES LABELS "unit;fuzz")
  endif()
endforeach()

# The seed generator of corpus/node and corpus/codec (make_corpus.sh).
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE formation_vehicle formation_hal_fake formation_world formation_host_warnings)
target_compile_definitions(make_seeds PRIVATE FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")
