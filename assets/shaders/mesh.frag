#version 330 core
// Headlight Blinn-Phong, two-sided (translucent walls are seen from inside), per-vertex colour
// times u_color; u_lit = 0 draws flat colour.
in vec3 v_position_W;
in vec3 v_normal_W;
in vec4 v_color;

uniform vec4 u_color;
uniform vec3 u_eye_W;
uniform float u_lit;
uniform float u_specular;

out vec4 frag_color;

void main() {
  vec4 base = v_color * u_color;
  vec3 v = normalize(u_eye_W - v_position_W);
  vec3 n = normalize(v_normal_W);
  if (dot(n, v) < 0.0) n = -n;
  // Headlight: the light sits at the eye, so the half vector is the view vector.
  float diffuse = max(dot(n, v), 0.0);
  float spec = pow(diffuse, 48.0) * u_specular;
  float shade = 0.28 + 0.72 * diffuse;
  vec3 lit = base.rgb * shade + vec3(spec);
  frag_color = vec4(mix(base.rgb, lit, u_lit), base.a);
}
