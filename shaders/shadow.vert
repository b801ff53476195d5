#version 330 core
#include "common.glsl"
layout(location = 0) in vec2 a_xy;   // quad corner, -1..1
uniform mat4 u_model;
uniform vec2 u_half;                 // half size across (x) and along (z)
out vec2 v_xy;

void main() {
    v_xy = a_xy;
    gl_Position = u_view_proj * (u_model * vec4(a_xy.x * u_half.x, 0.03, a_xy.y * u_half.y, 1.0));
}
