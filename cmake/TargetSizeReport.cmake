# cmake -P script: size report of the firmware core and the target images.
#   -DSIZE=arm-none-eabi-size -DFILES=a,b,... -DCPU= -DMACHINE= -DOUT=report.txt
# Archives are listed per object (text = code + read-only data, data = initialised
# RAM, also stored in flash, bss = zeroed RAM) with a total; images as linked.
# Flash use = text + data; static RAM = data + bss (the stack comes on top).
cmake_minimum_required(VERSION 3.25)
string(REPLACE "," ";" _files "${FILES}")
set(_report "size report for ${CPU} (QEMU ${MACHINE})\n")
foreach(f ${_files})
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "size report: ${f} does not exist")
  endif()
  get_filename_component(_name "${f}" NAME)
  execute_process(COMMAND ${SIZE} -t "${f}" OUTPUT_VARIABLE _out RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "size report: ${SIZE} failed on ${f}: ${_err}")
  endif()
  # Last line is the total: "text data bss dec hex (TOTALS)" (or the single file).
  string(REGEX MATCHALL "[^\n]+" _lines "${_out}")
  list(GET _lines -1 _last)
  string(REGEX MATCH "^ *([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" _m "${_last}")
  math(EXPR _flash "${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")
  math(EXPR _ram "${CMAKE_MATCH_2} + ${CMAKE_MATCH_3}")
  string(APPEND _report "\n== ${_name}: flash ${_flash} B (text ${CMAKE_MATCH_1} + data ${CMAKE_MATCH_2}), static RAM ${_ram} B (data ${CMAKE_MATCH_2} + bss ${CMAKE_MATCH_3})\n")
  if(_name MATCHES "\\.a$")
    # Strip the build directory from archive member lines.
    string(REPLACE "(ex ${f})" "" _out "${_out}")
    string(APPEND _report "${_out}")
  endif()
  string(APPEND _summary "${_name}\tflash ${_flash}\tram ${_ram}\n")
endforeach()
file(WRITE "${OUT}" "${_report}")
message("${_report}")
message("written: ${OUT}")
