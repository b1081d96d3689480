fibertwin_test(test_regress test_importers.cpp test_regress.cpp test_pfs.cpp)

# The whole recorded set (scenes/fields/), replayed by the command a user runs: `ctest -L regression`.
add_test(NAME regress_recorded_fields COMMAND fibertwin regress --threads 2)
set_tests_properties(regress_recorded_fields PROPERTIES LABELS regression TIMEOUT 600)
