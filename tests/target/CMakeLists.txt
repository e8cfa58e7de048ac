# Target images run under qemu-system-arm (cortex-m4f -> mps2-an386, cortex-m0plus ->
# microbit), forbidden-symbol checks and the size report. See docs/target.md.
include(TargetTest)

# --- the harness and the instruction counter
formation_add_target_test(NAME instr_calibration SOURCES images/instr_calibration.cpp RUNS 2)
formation_add_target_test(NAME fail_selftest SOURCES images/fail_selftest.cpp WILL_FAIL)
formation_add_target_test(NAME heap_selftest SOURCES images/heap_selftest.cpp WILL_FAIL)
