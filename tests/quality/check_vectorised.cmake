# Fails unless GCC vectorises every lane loop of the batch metric kernel (the lines after each
# MW_IVDEP in each of the comma-separated files SRC) in the AVX2 build: a change that makes the
# compiler fall back to scalar code (a branch, a byte-wide store in the loop) keeps every result
# right and costs a factor of 2-3, which no other test would notice. Run by ctest as
# quality_kernel_vectorises.
string(REPLACE "," ";" sources "${SRC}")
set(loops 0)
foreach(src IN LISTS sources)
  execute_process(
    COMMAND "${CXX}" -std=c++20 -O3 -DNDEBUG -march=x86-64-v3 -fno-math-errno -fno-trapping-math
            "-I${INC}" -fopt-info-vec-optimized -c "${src}" -o /dev/null
    RESULT_VARIABLE rc ERROR_VARIABLE report OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "compiling ${src} failed:\n${report}")
  endif()
  get_filename_component(name "${src}" NAME)
  # Lines as a list, one element per line: brackets and semicolons are CMake list syntax (an
  # unbalanced "[" in a comment would join every later line into one element).
  file(READ "${src}" text)
  string(REGEX REPLACE "[][;]" "_" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(number 0)
  set(file_loops 0)
  set(missing "")
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    if(line MATCHES "^ *MW_IVDEP *$")
      math(EXPR loop_line "${number} + 1")
      math(EXPR file_loops "${file_loops} + 1")
      string(FIND "${report}" "${name}:${loop_line}:" at)
      if(at EQUAL -1)
        list(APPEND missing ${loop_line})
      endif()
    endif()
  endforeach()
  if(file_loops EQUAL 0)
    message(FATAL_ERROR "no MW_IVDEP lane loops found in ${src}")
  endif()
  if(missing)
    message(FATAL_ERROR "these lane loops of ${src} no longer vectorise: lines ${missing}\n${report}")
  endif()
  math(EXPR loops "${loops} + ${file_loops}")
endforeach()
message(STATUS "all ${loops} lane loops vectorise")
