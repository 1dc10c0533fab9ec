# Core tests: the FNV-1a test vectors, the deadline schedules on a simulated clock.
ctr_add_test(core_test SOURCES fnv1a_test.cpp periodic_test.cpp DEPS ctr_core LABELS sanitize)
