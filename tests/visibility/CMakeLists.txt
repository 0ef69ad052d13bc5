# tests/visibility: visible-only selection against brute-force rays (core/select/visibility.h).
mw_add_test(test_visibility test_visibility.cpp)
