# deformations (core/deform): weights from geodesic distances, the motions, the prepared grab.
# Part of mw_core like the other modules: core/edit's deform operation uses it, and it uses
# core/geodesic, core/relax's surface projection and the model (docs/architecture.md).
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/weights.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/grab.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/motion.cpp
)
