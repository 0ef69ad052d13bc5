# feature lines and corners (core/features): shared by relaxation, drawing and selection
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/features.cpp
)
