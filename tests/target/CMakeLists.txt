# Target images run under qemu-system-arm (cortex-m4f -> mps2-an386, cortex-m0plus ->
# microbit), forbidden-symbol checks and the size report. See docs/target.md.
include(TargetTest)

# --- the harness and the instruction counter
formation_add_target_test(NAME instr_calibration SOURCES images/instr_calibration.cpp RUNS 2)
formation_add_target_test(NAME fail_selftest SOURCES images/fail_selftest.cpp WILL_FAIL)
formation_add_target_test(NAME heap_selftest SOURCES images/heap_selftest.cpp WILL_FAIL)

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
set(_image_files "")
foreach(img ${_images})
  list(APPEND _image_files $<TARGET_FILE:${img}>)
endforeach()
formation_add_symbol_check(NAME image_symbols FILES ${_image_files} NO_FPU)
formation_add_size_report(TARGETS formation_core ${_images})
