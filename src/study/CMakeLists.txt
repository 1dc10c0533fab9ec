# ctr_study: the paper's user study with simulated operators (Sec. V-C, Fig. 4): deterministic
# sessions in both modes per operator, the paired Wilcoxon signed-rank test, results and plots
# (gnuplot, called with a generated script), tip trajectories through the renderer.
set(CTR_STUDY_SOURCES wilcoxon.cpp study.cpp legs.cpp)
set(CTR_STUDY_DEPS ctr_session)
if(TARGET ctr_render)
  list(APPEND CTR_STUDY_SOURCES trajectories.cpp)
  list(APPEND CTR_STUDY_DEPS ctr_render)
else()
  list(APPEND CTR_STUDY_SOURCES trajectories_none.cpp)
endif()
ctr_add_module(study
  SOURCES ${CTR_STUDY_SOURCES}
  PUBLIC_DEPS ${CTR_STUDY_DEPS}
  PRIVATE_DEPS ctr_core Threads::Threads)
