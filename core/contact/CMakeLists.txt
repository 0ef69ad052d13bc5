# Penetration and perforation check between shell parts, part-to-part distances, and the
# automatic fix (core/contact, issue 17): a folder of mw_core like relax and deform. The fix is
# an edit operation the script runner calls, and the check uses relax/distance's closest-point
# code, so a library of its own would depend on mw_core and mw_core on it.
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/penetration.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/part_distance.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/penetration_fix.cpp
)
