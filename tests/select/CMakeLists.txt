# tests/select: lasso, selection sets and the expression language's names (issue 14).
mw_add_test(test_select test_lasso.cpp test_sets.cpp test_names.cpp)
