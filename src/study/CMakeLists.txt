# ctr_study: the paper's user study with simulated operators (Sec. V-C, Fig. 4): deterministic
# sessions in both modes per operator, the paired Wilcoxon signed-rank test, results and plots
# (gnuplot, called with a generated script).
ctr_add_module(study
  SOURCES wilcoxon.cpp study.cpp
  PUBLIC_DEPS ctr_session
  PRIVATE_DEPS ctr_core Threads::Threads)
