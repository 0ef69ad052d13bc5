# the edit layer (core/edit): edits as values, the document and its derived data, the history,
# edit scripts
target_sources(mw_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/edit.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/history.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/document.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/document_selection.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/relax_operation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/relax_local.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/deform_operation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/script.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/journal.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/journal_codec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/journal_read.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/journal_document.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/script_run.cpp
)
