ctr_add_test(study_wilcoxon_test
  SOURCES wilcoxon_test.cpp
  DEPS ctr_study
  LABELS "sanitize")
ctr_add_test(study_run_test
  SOURCES study_test.cpp
  DEPS ctr_study ctr_session)
ctr_add_test(study_legs_test
  SOURCES legs_test.cpp
  DEPS ctr_study ctr_session ctr_anatomy_test_meshes)
