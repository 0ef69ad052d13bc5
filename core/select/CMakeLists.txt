# selection expressions (core/select)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/selection_parse.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/selection.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/visibility.cpp
)
