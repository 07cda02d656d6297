datethin_add_unit_test(runtime_tests
  SOURCES config_test.cpp clock_test.cpp validate_test.cpp partition_test.cpp memory_test.cpp
    task_book_test.cpp refusal_test.cpp quantile_test.cpp
  LIBS datethin::runtime)
datethin_add_unit_test(runtime_threads_test
  SOURCES clock_threads_test.cpp
  LIBS datethin::runtime
  LABELS tsan)
