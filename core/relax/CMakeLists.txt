# relaxation, feature detection, surface projection (core/relax)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/surface.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/springs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/step_kernel.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fold_guard.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/hierarchical.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/acceptance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/relax.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/midside.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/distance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/report.cpp
)
# The SIMD kernel and its scalar twin must round alike: no fused multiply-add contraction. Source
# properties are directory-scoped: TARGET_DIRECTORY puts it where mw_core is defined (without it
# the option never reached the compiler; harmless so far, as the baseline x86-64 has no FMA).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/step_kernel.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fold_guard.cpp TARGET_DIRECTORY mw_core PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)
