# ctr_anatomy: meshes (assimp), Gamma in 3-d trees (nanoflann), inside test, d_col (1), and the
# procedural ventricle generator (OpenVDB volume to mesh). Heavy headers stay in their .cpp.
find_package(assimp REQUIRED)
find_package(nanoflann REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

ctr_add_module(anatomy
  SOURCES mesh_io.cpp mesh_ops.cpp anatomy.cpp collision.cpp generator.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS ctr_core assimp::assimp nanoflann::nanoflann OpenVDB::openvdb Threads::Threads)
