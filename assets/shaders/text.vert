#version 330 core
// Overlay quads in pixels (origin top left).
layout(location = 0) in vec2 a_pixel;
layout(location = 1) in vec2 a_uv;

uniform vec2 u_viewport;  // width, height [px]

out vec2 v_uv;

void main() {
  v_uv = a_uv;
  vec2 ndc = vec2(a_pixel.x / u_viewport.x * 2.0 - 1.0, 1.0 - a_pixel.y / u_viewport.y * 2.0);
  gl_Position = vec4(ndc, 0.0, 1.0);
}
