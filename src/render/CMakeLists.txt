# ctr_render: one OpenGL 3.3 core renderer for off-screen pictures (OSMesa, no display) and the
# desktop window of a real-time session (GLFW + Dear ImGui, window.h): anatomy, robot, path,
# targets, forces, text overlay; PNG screenshots and MP4 videos through OpenCV. OSMesa, GLFW,
# ImGui and OpenCV stay PRIVATE (docs/render.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CTR_OSMESA REQUIRED IMPORTED_TARGET osmesa)

# Debian 12's narrow OpenCV packages (libopencv-{core,imgproc,imgcodecs,videoio}-dev) ship neither
# OpenCVConfig.cmake nor opencv4.pc (those come with libopencv-dev): find the four libraries.
find_path(CTR_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(CTR_OPENCV_LIBS)
foreach(m core imgproc imgcodecs videoio)
  find_library(CTR_OPENCV_${m} opencv_${m} REQUIRED)
  list(APPEND CTR_OPENCV_LIBS ${CTR_OPENCV_${m}})
endforeach()
add_library(ctr_render_opencv INTERFACE)
target_include_directories(ctr_render_opencv SYSTEM INTERFACE ${CTR_OPENCV_INCLUDE_DIR})
target_link_libraries(ctr_render_opencv INTERFACE ${CTR_OPENCV_LIBS})

# assets/shaders/* embedded at build time: the fallback when no installed copy is found at run
# time (src/render/assets.cpp says in which order it looks).
file(GLOB CTR_RENDER_ASSET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/assets/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/assets/shaders/*.frag)
list(SORT CTR_RENDER_ASSET_FILES)
set(CTR_RENDER_ASSET_ENTRIES "")
foreach(f IN LISTS CTR_RENDER_ASSET_FILES)
  file(READ ${f} text)
  string(FIND "${text}" ")ctr_asset\"" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${f} contains the raw-string delimiter used to embed it")
  endif()
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/assets ${f})
  string(APPEND CTR_RENDER_ASSET_ENTRIES "    {\"${rel}\", R\"ctr_asset(${text})ctr_asset\"},\n")
endforeach()
configure_file(embedded_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CTR_RENDER_ASSET_FILES})

ctr_add_module(render
  SOURCES assets.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp gl_api.cpp
          osmesa_context.cpp geometry.cpp robot_shape.cpp text_atlas.cpp camera.cpp frame.cpp
          renderer.cpp image.cpp video.cpp scene_frames.cpp
  PUBLIC_DEPS ctr_scene ctr_kinematics Eigen3::Eigen
  PRIVATE_DEPS ctr_core ctr_anatomy PkgConfig::CTR_OSMESA ctr_render_opencv Threads::Threads)
# Frames of session logs (session_frames.h): only when ctr_session is configured (an optional
# edge, as in docs/architecture.md; the session never links the renderer).
if(TARGET ctr_session)
  target_sources(ctr_render PRIVATE session_frames.cpp)
  target_link_libraries(ctr_render PUBLIC ctr_session PRIVATE ctr_haptics)
  target_compile_definitions(ctr_render PUBLIC CTR_RENDER_HAS_SESSION=1)
  # The window (window.h): GLFW 3 and Debian's libimgui-dev (imgui.pc: a static libimgui.a
  # with the backends compiled in, headers under /usr/include/imgui{,/backends}). Optional: a
  # build without them has no --window.
  pkg_check_modules(CTR_GLFW QUIET IMPORTED_TARGET glfw3)
  pkg_check_modules(CTR_IMGUI QUIET imgui)
  find_path(CTR_IMGUI_BACKENDS imgui_impl_glfw.h PATHS ${CTR_IMGUI_INCLUDE_DIRS}
            PATH_SUFFIXES backends NO_DEFAULT_PATH)
  if(CTR_GLFW_FOUND AND CTR_IMGUI_FOUND AND CTR_IMGUI_BACKENDS)
    add_library(ctr_render_imgui INTERFACE)
    # SYSTEM: the library's headers are not held to our warnings.
    target_include_directories(ctr_render_imgui SYSTEM INTERFACE ${CTR_IMGUI_INCLUDE_DIRS}
                               ${CTR_IMGUI_BACKENDS})
    target_link_directories(ctr_render_imgui INTERFACE ${CTR_IMGUI_LIBRARY_DIRS})
    target_link_libraries(ctr_render_imgui INTERFACE ${CTR_IMGUI_LIBRARIES} PkgConfig::CTR_GLFW
                          ${CMAKE_DL_LIBS})
    target_sources(ctr_render PRIVATE glfw_context.cpp window.cpp)
    target_link_libraries(ctr_render PRIVATE ctr_render_imgui)
    target_compile_definitions(ctr_render PUBLIC CTR_RENDER_HAS_WINDOW=1)
    message(STATUS "ctr_render: the session window (GLFW ${CTR_GLFW_VERSION}, ImGui "
                   "${CTR_IMGUI_VERSION})")
  else()
    message(STATUS "ctr_render: no session window (needs libglfw3-dev and libimgui-dev)")
  endif()
endif()
# Asset lookup (assets.cpp): the installed copy relative to the executable, then the embedded
# copy; no source or build path is compiled in. The install rule is in the root CMakeLists.txt.
set_property(SOURCE assets.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             CTR_DATA_FROM_BINDIR="${CTR_DATA_FROM_BINDIR}")
