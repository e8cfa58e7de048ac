# cmake -P script: forbidden-symbol check over objects, archives or images.
#   -DNM=arm-none-eabi-nm -DFILES=a,b,... [-DALLOW=regex] [-DEXPECT=s1,s2,...]
#   [-DOBJDUMP=arm-none-eabi-objdump]
# Lists every symbol (defined or referenced) with nm and fails if one is forbidden in
# the firmware core: the heap, C++ allocation and exceptions, soft-float helpers, and
# 64-bit division (a slow library call on Cortex-M). ALLOW exempts names (used for
# whole images, see docs/target.md). With EXPECT the verdict is inverted: pass iff the
# forbidden names found includes every name in EXPECT (the negative test of this check).
# With OBJDUMP the files are also disassembled and any floating-point arithmetic or
# conversion instruction (a v* mnemonic with an .f16/.f32/.f64 type, or vcvt*) is
# reported as "fpu:<mnemonic>": the core has no floating point, and on the Cortex-M4F a
# float operation is an instruction, not a library call. Moves through FPU registers
# (vmov, vldr, vstr, vpush, vpop without a float type) are not floating point: GCC uses
# d registers as 64-bit scratch for integer data in hard-float builds.
cmake_minimum_required(VERSION 3.25)
set(_forbidden
  "malloc" "free" "calloc" "realloc" "memalign" "aligned_alloc" "posix_memalign"
  "_malloc_r" "_free_r" "_calloc_r" "_realloc_r" "_sbrk" "_sbrk_r"
  "_Zn[wa][jm].*" "_Zd[la]Pv.*"
  "__cxa_throw" "__cxa_allocate_exception" "__cxa_begin_catch" "__cxa_rethrow"
  "__gxx_personality_v0" "_Unwind_Resume"
  "__aeabi_f.*" "__aeabi_d.*" "__aeabi_[ui]*2[fd]" "__aeabi_l2[fd]" "__aeabi_ul2[fd]"
  "__aeabi_ldivmod" "__aeabi_uldivmod"
  "__(u)?(div|mod|divmod)di[34]"
  "__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord)[sd]f[23]"
  "__(fix|fixuns|float|floatun|extend|trunc)[a-z]*[sd]f[a-z0-9]*")
list(JOIN _forbidden "|" _re)
set(_re "^(${_re})$")

string(REPLACE "," ";" _files "${FILES}")
string(REPLACE "," ";" _expect "${EXPECT}")
set(_found "")
foreach(f ${_files})
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "symbol check: ${f} does not exist")
  endif()
  execute_process(COMMAND ${NM} -A "${f}" OUTPUT_VARIABLE _out RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "symbol check: ${NM} failed on ${f}: ${_err}")
  endif()
  string(REPLACE "\n" ";" _lines "${_out}")
  foreach(line ${_lines})
    # "file[:member]:  value T name" or "file[:member]:          U name"
    if(line MATCHES "^(.*): *[0-9a-fA-F]* ([A-Za-z]) ([^ ]+)$")
      set(_where "${CMAKE_MATCH_1}")
      set(_kind "${CMAKE_MATCH_2}")
      set(_sym "${CMAKE_MATCH_3}")
      if(_sym MATCHES "${_re}")
        if(ALLOW AND _sym MATCHES "${ALLOW}")
          continue()
        endif()
        message("forbidden: ${_sym} (${_kind}) in ${_where}")
        list(APPEND _found ${_sym})
      endif()
    endif()
  endforeach()
  if(OBJDUMP)
    execute_process(COMMAND ${OBJDUMP} -d "${f}" OUTPUT_VARIABLE _dis RESULT_VARIABLE _rc ERROR_VARIABLE _err)
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "symbol check: ${OBJDUMP} failed on ${f}: ${_err}")
    endif()
    # "   8:\tee20 0a20 \tvmul.f32\ts0, s0, s1"
    string(REGEX MATCHALL "\n[ 0-9a-f]+:\t[0-9a-f ]+\t(v[a-z]+\\.f(16|32|64)[a-z0-9.]*|vcvt[a-z0-9.]*)[^\n]*" _fpu "${_dis}")
    foreach(insn ${_fpu})
      string(REGEX REPLACE ".*\t(v[a-z0-9.]+).*" "\\1" _mn "${insn}")
      string(STRIP "${insn}" _shown)
      message("forbidden FPU instruction in ${f}: ${_shown}")
      list(APPEND _found "fpu:${_mn}")
    endforeach()
  endif()
endforeach()
list(REMOVE_DUPLICATES _found)
list(SORT _found)
list(LENGTH _files _nfiles)

if(_expect)
  set(_missing "")
  foreach(e ${_expect})
    if(NOT e IN_LIST _found)
      list(APPEND _missing ${e})
    endif()
  endforeach()
  if(_missing)
    message(FATAL_ERROR "negative test: the check missed '${_missing}' (found '${_found}')")
  endif()
  message("negative test OK: the check detected ${_found}")
elseif(_found)
  message(FATAL_ERROR "forbidden symbols referenced: ${_found}")
else()
  message("no forbidden symbol in ${_nfiles} file(s): ${_files}")
endif()
