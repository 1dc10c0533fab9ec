# ctr_planner: the on-line query over a built roadmap (SPEC 4): source and target selection
# (8)-(10), parallel A* on a persistent pool, centripetal Catmull-Rom smoothing.
ctr_add_module(planner
  SOURCES planner.cpp search.cpp search_graph.cpp catmull_rom.cpp weight.cpp path_quality.cpp shortcut.cpp
          path_csv.cpp
  PUBLIC_DEPS ctr_roadmap Eigen3::Eigen Threads::Threads)
