# ctr_anatomy: meshes (assimp; MAT files through matio), Gamma in 3-d trees (nanoflann), inside
# test, d_col (1), and the procedural ventricle generator (OpenVDB volume to mesh). Heavy headers
# stay in their .cpp.
find_package(assimp REQUIRED)
find_package(PkgConfig REQUIRED)
# libmatio-dev: MAT v5 (v7.3, HDF5, is refused: docs/anatomy.md). GLOBAL: the anatomy tests and the fuzz corpus writer
# write MAT files with it.
pkg_check_modules(CTR_MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
find_package(ZLIB REQUIRED)  # mesh_mat.cpp inflates compressed MAT variables to check them
find_package(nanoflann REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

ctr_add_module(anatomy
  SOURCES mesh_io.cpp mesh_mat.cpp mesh_ops.cpp anatomy.cpp collision.cpp generator.cpp
          tip_route.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS ctr_core assimp::assimp nanoflann::nanoflann OpenVDB::openvdb Threads::Threads
               PkgConfig::CTR_MATIO ZLIB::ZLIB)
