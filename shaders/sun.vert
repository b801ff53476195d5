#version 330 core
#include "common.glsl"
// A small quad facing the eye around the sun direction, added over the sky.
layout(location = 0) in vec2 a_corner;   // -1..1
uniform float u_size;                    // half size, as a fraction of the unit direction
out vec2 v_corner;

void main() {
    vec3 s = u_sun_dir.xyz;
    vec3 r = normalize(cross(s, abs(s.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 u = cross(r, s);
    vec3 d = s + (r * a_corner.x + u * a_corner.y) * u_size;
    v_corner = a_corner;
    gl_Position = (u_view_proj * vec4(d, 0.0)).xyww;
}
