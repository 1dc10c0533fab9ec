# IK tests. ik_cost_test and ik_optimizer_test: cost, ramps, time bounds (ASan/UBSan);
# ik_pool_test: threads, arbitration and snapshots (TSan).
ctr_add_test(ik_cost_test SOURCES cost_test.cpp DEPS ctr_ik LABELS sanitize)
ctr_add_test(ik_optimizer_test SOURCES optimizer_test.cpp DEPS ctr_ik LABELS sanitize)
ctr_add_test(ik_pool_test SOURCES pool_test.cpp DEPS ctr_ik LABELS "sanitize;threads")
ctr_add_test(ik_scene_test SOURCES scene_test.cpp DEPS ctr_ik LABELS sanitize COST 23)
ctr_add_test(ik_failure_test SOURCES failure_test.cpp DEPS ctr_ik LABELS "sanitize")
ctr_add_test(ik_cold_start_test SOURCES cold_start_test.cpp DEPS ctr_ik LABELS sanitize)
