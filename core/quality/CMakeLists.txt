# quality metric sources (core/quality)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metrics_reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metric_kernel.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/metric_kernel_float.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/criteria.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/criteria_json.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/evaluator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/report.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/midside_metric.cpp
)
# The batch kernel (both files) is written to vectorise: sqrt must not set errno (a library call
# otherwise) and guarded divisions must be if-convertible (Meshwright never enables FP exceptions).
# GCC: scheduling before register allocation, pressure-aware: the lane loops hold more values than
# the 16 vector registers and GCC's default order (none before allocation on x86) spills more;
# 8-11 % faster kernels on the reference machine.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/metric_kernel.cpp ${CMAKE_CURRENT_SOURCE_DIR}/metric_kernel_float.cpp
  TARGET_DIRECTORY mw_core PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;$<$<CXX_COMPILER_ID:GNU>:-fschedule-insns;-fsched-pressure>")
