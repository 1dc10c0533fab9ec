# Core tests: the FNV-1a test vectors.
ctr_add_test(core_test SOURCES fnv1a_test.cpp DEPS ctr_core LABELS sanitize)
