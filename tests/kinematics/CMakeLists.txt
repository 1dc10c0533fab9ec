ctr_add_test(kinematics_test SOURCES kinematics_test.cpp test_robots.cpp DEPS ctr_kinematics
             LABELS "sanitize")
ctr_add_test(stability_test SOURCES stability_test.cpp test_robots.cpp DEPS ctr_kinematics)
