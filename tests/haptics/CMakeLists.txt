# Haptics tests. sanitize: ASan+UBSan in CI; threads: TSan in CI.
ctr_add_test(haptics_protocol_test SOURCES protocol_test.cpp DEPS ctr_haptics LABELS "sanitize")
ctr_add_test(haptics_friction_test SOURCES friction_test.cpp DEPS ctr_haptics LABELS "sanitize")
ctr_add_test(haptics_tick_test SOURCES tick_test.cpp DEPS ctr_haptics LABELS "sanitize")
ctr_add_test(haptics_log_test SOURCES session_log_test.cpp DEPS ctr_haptics LABELS "sanitize")
ctr_add_test(haptics_snapshot_test SOURCES snapshot_test.cpp DEPS ctr_haptics LABELS "threads;sanitize")
ctr_add_test(haptics_device_test SOURCES device_test.cpp DEPS ctr_haptics LABELS "threads")
ctr_add_test(haptics_log_hardening_test SOURCES log_hardening_test.cpp DEPS ctr_haptics LABELS "sanitize")
ctr_add_test(haptics_failure_test SOURCES failure_test.cpp DEPS ctr_haptics LABELS "sanitize")
