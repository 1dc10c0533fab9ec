# ctr_core: header-only basics under include/ctr/core that several modules share (the FNV-1a
# content hash, the seqlock snapshot). Depends on nothing; every module may link it.
add_library(ctr_core INTERFACE)
add_library(ctr::core ALIAS ctr_core)
target_include_directories(ctr_core INTERFACE ${PROJECT_SOURCE_DIR}/include)
