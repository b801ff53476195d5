#version 330 core
#include "common.glsl"
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;   // rgb albedo, a = shininess (1 = lamp: unlit)
uniform mat4 u_model;
out vec3 v_world;
flat out vec3 v_normal;
flat out vec4 v_color;

void main() {
    vec4 w = u_model * vec4(a_pos, 1.0);
    v_world = w.xyz;
    v_normal = mat3(u_model) * a_normal;
    v_color = a_color;
    gl_Position = u_view_proj * w;
}
