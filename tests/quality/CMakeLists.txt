# tests/quality: metrics, criteria, evaluation, reports, `meshwright check`, agreement with VTK.
mw_add_test(test_quality
  test_metrics_known.cpp
  test_metrics_twin.cpp
  test_criteria.cpp
  test_evaluator.cpp
  test_report.cpp
  test_check_cli.cpp
  test_time_step_material.cpp
)
mw_add_test(test_midside_metric test_midside_metric.cpp)

# The VTK agreement test runs tests/quality/vtk_quality.py with a Python 3 that has VTK
# (python3-vtk9). Debian's /usr/bin/python3 has it; a python3 earlier on PATH (pyenv, a venv)
# may not, so the first interpreter that imports VTK's Verdict module is taken. None found: the
# test fails and says so.
set(MW_VTK_PYTHON "" CACHE FILEPATH "Python 3 with VTK (python3-vtk9) for the quality cross-checks")
if(NOT MW_VTK_PYTHON)
  find_program(MW_PATH_PYTHON3 NAMES python3)
  foreach(candidate /usr/bin/python3 ${MW_PATH_PYTHON3})
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import vtkmodules.vtkFiltersVerdict"
                      RESULT_VARIABLE mw_vtk_rc OUTPUT_QUIET ERROR_QUIET)
      if(mw_vtk_rc EQUAL 0)
        set(MW_VTK_PYTHON "${candidate}" CACHE FILEPATH "Python 3 with VTK (python3-vtk9) for the quality cross-checks" FORCE)
        break()
      endif()
    endif()
  endforeach()
endif()
if(NOT MW_VTK_PYTHON)
  message(WARNING "No Python 3 with VTK found: test_quality_vtk will fail (install python3-vtk9)")
endif()
mw_add_test(test_quality_vtk test_vtk_agreement.cpp)
target_compile_definitions(test_quality_vtk PRIVATE
  MW_VTK_PYTHON="${MW_VTK_PYTHON}"
  MW_VTK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/vtk_quality.py")

# The batch kernel's lane loops must stay vectorised (GCC on x86-64; see check_vectorised.cmake).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_test(NAME quality_kernel_vectorises COMMAND ${CMAKE_COMMAND}
    -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${PROJECT_SOURCE_DIR}/core/quality/metric_kernel.cpp,${PROJECT_SOURCE_DIR}/core/quality/metric_kernel_float.cpp
    -DINC=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorised.cmake)
endif()
