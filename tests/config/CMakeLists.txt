# Robot file loading: shipped files against the spec numbers, broken files, seeded fuzz.
ctr_add_test(config_robot_file_test SOURCES robot_file_test.cpp DEPS ctr_config LABELS sanitize)
ctr_add_test(config_robot_file_fuzz_test SOURCES robot_file_fuzz_test.cpp DEPS ctr_config
             LABELS sanitize)
