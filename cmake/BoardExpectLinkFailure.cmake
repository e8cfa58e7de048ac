# cmake -P script: build TARGET in BUILD_DIR and pass iff the build fails with EXPECT in
# its output (the STM32F405 image's "a heap use fails to link" test, docs/board.md).
#   -DBUILD_DIR= -DTARGET= -DEXPECT=
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  OUTPUT_VARIABLE _out ERROR_VARIABLE _out RESULT_VARIABLE _rc)
message("${_out}")
if(_rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} linked, but it must not (a heap use went unnoticed)")
endif()
string(FIND "${_out}" "${EXPECT}" _at)
if(_at EQUAL -1)
  message(FATAL_ERROR "${TARGET} failed to build, but not with '${EXPECT}'")
endif()
message("OK: ${TARGET} fails to link with '${EXPECT}'")
