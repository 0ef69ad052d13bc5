# relaxation, feature detection, surface projection (core/relax)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/features.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/surface.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/springs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/step_kernel.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/hierarchical.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/acceptance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/relax.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/distance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/report.cpp
)
# The SIMD kernel and its scalar twin must round alike: no fused multiply-add contraction.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/step_kernel.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
