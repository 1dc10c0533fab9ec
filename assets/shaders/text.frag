#version 330 core
// Glyph coverage from the font atlas (red channel) times u_color.
in vec2 v_uv;

uniform sampler2D u_atlas;
uniform vec4 u_color;

out vec4 frag_color;

void main() {
  float coverage = texture(u_atlas, v_uv).r;
  frag_color = vec4(u_color.rgb, u_color.a * coverage);
}
