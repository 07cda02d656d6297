datethin_add_unit_test(report_tests SOURCES chain_test.cpp report_page_test.cpp LIBS datethin_report)
# Building the program builds its unit tests too, so `ctest -L unit -R Report` never runs a stale binary.
add_dependencies(datethin-report report_tests)
