ctr_add_test(planner_test
  SOURCES astar_test.cpp spline_test.cpp path_quality_test.cpp
  DEPS ctr_planner
  LABELS "sanitize")
ctr_add_test(planner_pool_test
  SOURCES pool_test.cpp
  DEPS ctr_planner
  LABELS "sanitize;threads")
ctr_add_test(planner_post_process_test
  SOURCES post_process_test.cpp
  DEPS ctr_planner
  LABELS "sanitize")
