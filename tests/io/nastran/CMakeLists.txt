# tests/io/nastran: mw_add_test() lines of the nastran reader/writer tests.
mw_add_test(test_nastran
  test_nastran_fields.cpp
  test_nastran_coords.cpp
  test_nastran_errors.cpp
  test_nastran_decks.cpp
  test_nastran_edits.cpp
  test_nastran_export.cpp
  test_nastran_materials.cpp
  test_nastran_hostile.cpp
  test_nastran_quick_lex.cpp  # the fast GRID / shell path against lex_card (issue 13)
)
