add_subdirectory(lsdyna)
add_subdirectory(radioss)
add_subdirectory(nastran)
add_subdirectory(abaqus)
# Deck-independent I/O tests (lossless driver, cross-format conversion) are added below.
mw_add_test(test_conversion test_conversion.cpp)
mw_add_test(test_conversion_calculix test_conversion_calculix.cpp abaqus/calculix_harness.cpp)
mw_add_test(test_safe_io test_safe_io.cpp)
# Cross-format export: materials carried or named, --strict on any loss; block-parallel text
# byte-identical to the plain formatter (issue 13).
mw_add_test(test_export_materials test_export_materials.cpp)
mw_add_test(test_export_identity test_export_identity.cpp)
# Fresh exports of every format against golden hashes of the bytes and the exact errors (issue 13).
mw_add_test(test_export_golden test_export_golden.cpp)
mw_add_test(test_format_fast test_format_fast.cpp)  # format_real_fit against its reference, millions of values
# Nastran small / large / free field forms of one mesh and the block-parallel scan (issue 13).
mw_add_test(test_nastran_forms test_nastran_forms.cpp)
