# tests/io/radioss: mw_add_test() lines of the radioss reader/writer tests.
mw_add_test(test_radioss
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_cards.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_errors.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_write.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_decks.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_materials.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_radioss_hostile.cpp
)
