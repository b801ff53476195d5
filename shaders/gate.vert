#version 330 core
#include "common.glsl"
// A gate mesh is made once in gate space: x across from one road edge (a_side says which),
// y up, z along; each gate places it on its own frame and width.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_side;   // -1 left edge, +1 right edge, 0 centre
layout(location = 3) in vec2 a_uv;
layout(location = 4) in float a_part;   // 0 frame, 1 banner, 2 painted line on the road

uniform vec3 u_origin;
uniform vec3 u_right;
uniform vec3 u_up;
uniform vec3 u_forward;
uniform float u_half_width;

out vec3 v_light;
out vec4 v_fog;
out vec2 v_uv;
flat out float v_part;

void main() {
    float x = a_side * u_half_width + a_pos.x;
    vec3 w = u_origin + u_right * x + u_up * a_pos.y + u_forward * a_pos.z;
    vec3 n = normalize(u_right * a_normal.x + u_up * a_normal.y + u_forward * a_normal.z);
    v_light = light_at(n);
    v_fog = fog_at(w);
    v_uv = vec2(a_uv.x, a_uv.y);
    v_part = a_part;
    gl_Position = u_view_proj * vec4(w, 1.0);
}
