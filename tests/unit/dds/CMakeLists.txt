datethin_add_unit_test(dds_tests
  SOURCES json_test.cpp qos_test.cpp raw_test.cpp shutdown_test.cpp sequence_gaps_test.cpp fields_cover_idl_test.cpp
    contract_test.cpp topic_policy_test.cpp task_outcome_test.cpp
  LIBS datethin::dds)
# The field lists are checked against the IDL's text.
target_compile_definitions(dds_tests PRIVATE DATETHIN_IDL_PATH="${PROJECT_SOURCE_DIR}/idl/datethin.idl")
