# the edit layer (core/edit)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/script.cpp
)
