cmake_minimum_required(VERSION 3.25)
# cmake -P: the generator run twice with the build's seed writes byte-identical files,
# equal to the build's own (so a target build, which generates separately, records the
# same vectors as the host build).  -DGEN= -DGROUP= -DSEED= -DCOUNT= -DREF= -DTMP=
file(MAKE_DIRECTORY ${TMP})
foreach(i 1 2)
  file(REMOVE ${TMP}/run${i}.cpp)
  execute_process(COMMAND ${GEN} --group ${GROUP} --seed ${SEED} --count ${COUNT} --out ${TMP}/run${i}.cpp
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "generator failed (${rc})")
  endif()
endforeach()
foreach(other ${TMP}/run2.cpp ${REF})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${TMP}/run1.cpp ${other} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "golden vectors differ: ${TMP}/run1.cpp vs ${other}")
  endif()
endforeach()
file(SIZE ${TMP}/run1.cpp sz)
message("golden ${GROUP}: deterministic (${sz} bytes, identical over 2 runs and the build's copy)")
