# cmake -P script: run one target image under QEMU (see TargetTest.cmake).
#   -DQEMU= -DMACHINE= -DSHIFT= -DELF= -DRUNS=1|2 -DTIMEOUT=seconds
# Passes iff every run exits with status 0 (semihosting SYS_EXIT_EXTENDED carries
# main's return value to QEMU's exit status) and printed "main returned 0". With
# RUNS=2 every line mentioning "instr" must also be identical between runs.
cmake_minimum_required(VERSION 3.25)
foreach(v QEMU MACHINE SHIFT ELF RUNS TIMEOUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "TargetRunQemu: -D${v}= missing")
  endif()
endforeach()

set(_cmd ${QEMU} -M ${MACHINE} -nographic -monitor none -serial null
  -semihosting-config enable=on,target=native -icount shift=${SHIFT} -kernel ${ELF})
string(REPLACE ";" " " _shown "${_cmd}")
message("run: ${_shown}")

set(_failed FALSE)
set(_first_instr "")
foreach(run RANGE 1 ${RUNS})
  execute_process(COMMAND ${_cmd}
    INPUT_FILE /dev/null
    OUTPUT_VARIABLE _out ERROR_VARIABLE _out
    RESULT_VARIABLE _rc TIMEOUT ${TIMEOUT})
  message("--- run ${run} output:\n${_out}--- run ${run} exit status: ${_rc}")
  if(NOT _rc STREQUAL "0")
    message("FAIL: QEMU exit status '${_rc}' (main's status, or a fault/heap trap, or a timeout)")
    set(_failed TRUE)
  endif()
  if(NOT _out MATCHES "formation-target: main returned 0\n")
    message("FAIL: the image did not report 'main returned 0'")
    set(_failed TRUE)
  endif()
  string(REGEX MATCHALL "[^\n]*instr[^\n]*\n" _instr "${_out}")
  if(run EQUAL 1)
    set(_first_instr "${_instr}")
  elseif(NOT _instr STREQUAL _first_instr)
    message("FAIL: instruction counts differ between run 1 and run ${run}")
    set(_failed TRUE)
  endif()
endforeach()
if(RUNS GREATER 1 AND NOT _failed)
  list(LENGTH _first_instr _n)
  message("repeatable: ${_n} instr lines identical over ${RUNS} runs")
endif()
if(_failed)
  message(FATAL_ERROR "target image failed: ${ELF}")
endif()
