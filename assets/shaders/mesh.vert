#version 330 core
// Lit meshes: anatomy, robot tubes, spheres, arrows. Positions in world metres.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;

uniform mat4 u_model;       // object to world
uniform mat3 u_normal_mat;  // inverse transpose of u_model's upper 3x3
uniform mat4 u_view_proj;   // world to clip

out vec3 v_position_W;
out vec3 v_normal_W;
out vec4 v_color;

void main() {
  vec4 p_W = u_model * vec4(a_position, 1.0);
  v_position_W = p_W.xyz;
  v_normal_W = u_normal_mat * a_normal;
  v_color = a_color;
  gl_Position = u_view_proj * p_W;
}
