# Target images run under qemu-system-arm (cortex-m4f -> mps2-an386, cortex-m0plus ->
# microbit), forbidden-symbol checks and the size report. See docs/target.md.
include(TargetTest)

# --- the harness and the instruction counter
formation_add_target_test(NAME instr_calibration SOURCES images/instr_calibration.cpp RUNS 2)
formation_add_target_test(NAME fail_selftest SOURCES images/fail_selftest.cpp WILL_FAIL)
formation_add_target_test(NAME heap_selftest SOURCES images/heap_selftest.cpp WILL_FAIL)

# --- golden vectors: a host build of the core and the generator (ExternalProject: this
# cross build has no host compiler), run at build time; each group's image recomputes
# its sets on the target. The seed and count are the host preset's defaults, so both
# builds record identical vectors (tests/target/gen, golden_gen_deterministic_*).
include(ExternalProject)
set(FORMATION_GOLDEN_SEED 20261213 CACHE STRING "seed of the golden-vector generator")
set(FORMATION_GOLDEN_COUNT 200 CACHE STRING "golden vectors per pure op")
# One generated source and one image per group (golden_groups.hpp lists them).
set(FORMATION_GOLDEN_GROUPS fixed control node autopilot)
set(_gen_bin ${CMAKE_CURRENT_BINARY_DIR}/golden_host)
set(_gen_exe ${_gen_bin}/formation_golden_gen)
set(_golden_outputs "")
foreach(group ${FORMATION_GOLDEN_GROUPS})
  list(APPEND _golden_outputs ${CMAKE_CURRENT_BINARY_DIR}/golden_${group}.cpp)
endforeach()
ExternalProject_Add(golden_host
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/gen
  BINARY_DIR ${_gen_bin}
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=RelWithDebInfo
    -DFORMATION_GOLDEN_SEED=${FORMATION_GOLDEN_SEED} -DFORMATION_GOLDEN_COUNT=${FORMATION_GOLDEN_COUNT}
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${_gen_bin} --target formation_golden_gen
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${_gen_exe})
set(_gen_cmds "")
foreach(group ${FORMATION_GOLDEN_GROUPS})
  list(APPEND _gen_cmds COMMAND ${_gen_exe} --group ${group} --seed ${FORMATION_GOLDEN_SEED}
    --count ${FORMATION_GOLDEN_COUNT} --out ${CMAKE_CURRENT_BINARY_DIR}/golden_${group}.cpp)
endforeach()
# Always run (the generator rewrites a file only when its bytes change).
ExternalProject_Add_Step(golden_host generate
  ${_gen_cmds}
  DEPENDEES build
  ALWAYS ON
  BYPRODUCTS ${_golden_outputs}
  COMMENT "golden vectors from the host build: ${FORMATION_GOLDEN_GROUPS}")

foreach(group ${FORMATION_GOLDEN_GROUPS})
  string(TOUPPER ${group} _G)
  formation_add_target_test(NAME golden_${group}
    SOURCES images/golden_main.cpp ${CMAKE_CURRENT_BINARY_DIR}/golden_${group}.cpp
    LIBS formation_core formation_hal_fake RUNS 2)
  target_include_directories(golden_${group} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(golden_${group} PRIVATE GOLDEN_GROUP_${_G}=1)
  add_dependencies(golden_${group} golden_host)
endforeach()

# Bare instruction counts of the hot calls (docs/performance.md), on the recorded inputs.
formation_add_target_test(NAME perf
  SOURCES images/perf_main.cpp ${CMAKE_CURRENT_BINARY_DIR}/golden_control.cpp
  LIBS formation_core formation_hal_fake RUNS 2)
target_include_directories(perf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(perf golden_host)

# Full vehicle step, fixed point against the same step in single-precision float
# (docs/performance.md, "Full vehicle step"). The float port lives only in this image
# (hard-float FPU on the M4F, soft float on the M0+); the core's own symbol check
# (core_symbols, the archive only) is untouched, and this image has its own check below.
formation_add_target_test(NAME step_bench
  SOURCES images/step_bench.cpp images/step_float.cpp ${CMAKE_CURRENT_BINARY_DIR}/golden_control.cpp
    images/autopilot_bench.cpp ${CMAKE_CURRENT_BINARY_DIR}/golden_autopilot.cpp
  LIBS formation_core formation_hal_fake m RUNS 2)
target_include_directories(step_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(images/step_float.cpp images/autopilot_bench.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
add_dependencies(step_bench golden_host)

# The HAL conformance checks (docs/porting.md, "Checking a port") on this CPU.
formation_add_target_test(NAME hal_conformance SOURCES images/hal_conformance.cpp
  LIBS formation_hal_conformance formation_hal_fake)

# The control core as a node links it, with only the BSP around it (size report).
formation_add_target_test(NAME footprint SOURCES images/footprint_main.cpp LIBS formation_core)
target_include_directories(footprint PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# --- forbidden symbols: the core's objects reference no heap, no exception machinery,
# no soft-float helper, no 64-bit division; on the M4F no FPU instruction either.
formation_add_symbol_check(NAME core_symbols FILES $<TARGET_FILE:formation_core> NO_FPU)
# The check's negative test: a probe object with each forbidden thing in it.
add_library(formation_forbidden_probe STATIC probe/forbidden_probe.cpp)
target_compile_options(formation_forbidden_probe PRIVATE -O1)
set(_probe_expect malloc free _Znwj __aeabi_ldivmod __aeabi_dmul)
if(FORMATION_CPU STREQUAL "cortex-m4f")
  list(APPEND _probe_expect fpu:vmul.f32)   # single precision is in hardware there
else()
  list(APPEND _probe_expect __aeabi_fmul)
endif()
formation_add_symbol_check(NAME symbols_selftest FILES $<TARGET_FILE:formation_forbidden_probe>
  NO_FPU EXPECT ${_probe_expect})

# --- whole images and the size report (keep last: they list every image above).
get_property(_images GLOBAL PROPERTY FORMATION_TARGET_IMAGES)
list(REMOVE_ITEM _images heap_selftest)   # calls malloc on purpose
list(REMOVE_ITEM _images step_bench)      # float on purpose (its own check below)
set(_image_files "")
foreach(img ${_images})
  list(APPEND _image_files $<TARGET_FILE:${img}>)
endforeach()
formation_add_symbol_check(NAME image_symbols FILES ${_image_files} NO_FPU)
# The float benchmark: no heap, no exceptions, no 64-bit division, and single precision
# only (no double helper on either CPU). Single-precision helpers are allowed: the M0+
# has no FPU, and on the M4F the int64 -> float conversions of the set-up outside the
# measured step are library calls (the step itself is FPU instructions there).
set(_float_allow "^(__aeabi_f[a-z0-9]*|__aeabi_[ui]*2f|__aeabi_u?l2f|__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord)sf[23]|__(fix|fixuns|float|floatun)[a-z]*sf[a-z0-9]*)$")
formation_add_symbol_check(NAME step_bench_symbols FILES $<TARGET_FILE:step_bench> ALLOW "${_float_allow}")
formation_add_size_report(TARGETS formation_core ${_images})
