# selection expressions, lasso and selection sets (core/select)
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/selection_parse.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/selection.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/visibility.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lasso.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sets.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/feature_region.cpp
)
