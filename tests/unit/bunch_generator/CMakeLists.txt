datethin_add_unit_test(bunch_generator_unit_tests
  SOURCES node_parts_test.cpp generator_logic_test.cpp dataset_test.cpp ended_ledger_test.cpp
  LIBS bunch_generator_core datethin::vision opencv_imgcodecs)
# The dataset files against the mapper's reader (datethin::learning's dataset parser).
datethin_add_unit_test(bunch_generator_dataset_format_tests
  SOURCES dataset_format_test.cpp
  LIBS bunch_generator_core datethin::learning)
