# Renderer tests. render_unit_test: no GL (assets, geometry, overlay text, the image measure).
# render_golden_test: off-screen pictures of the default scene and of a session-log frame against
# tests/data/render/*.png (skips only when no OSMesa context can be made); release suite.
ctr_add_test(render_unit_test
  SOURCES render_unit_test.cpp
  DEPS ctr_render
  LABELS "sanitize")
target_include_directories(render_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/src/render)
if(TARGET ctr_session)
  ctr_add_test(render_golden_test
    SOURCES render_golden_test.cpp
    DEPS ctr_render ctr_session ctr_scene)
endif()
if(TARGET ctrguide)
  add_test(NAME render_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render_cli_test.sh $<TARGET_FILE:ctrguide>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(render_cli PROPERTIES TIMEOUT 300 COST 45)
endif()
# The session window under Xvfb with real key events (xdotool): skips (77) without xvfb-run,
# xdotool or a GLX 3.3 core context. Not sanitize/threads: it runs the real-time session.
if(TARGET ctrguide AND TARGET ctr_session)
  get_target_property(ctr_render_defs ctr_render INTERFACE_COMPILE_DEFINITIONS)
  if("CTR_RENDER_HAS_WINDOW=1" IN_LIST ctr_render_defs)
    add_executable(image_compare image_compare.cpp)
    target_link_libraries(image_compare PRIVATE ctr_render)
    add_test(NAME render_window
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/window_test.sh $<TARGET_FILE:ctrguide>
                     ${PROJECT_SOURCE_DIR} $<TARGET_FILE:image_compare>)
    set_tests_properties(render_window PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 COST 24
                         LABELS "window")
  endif()
endif()
