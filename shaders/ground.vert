#version 330 core
#include "common.glsl"
// A disc of rings around the eye: fog and light are computed per vertex, and the rings are
// spaced so that the fog between two rings is close to linear.
layout(location = 0) in vec2 a_xz;   // offset from the eye (m)
uniform vec3 u_center;               // eye x, ground height, eye z
uniform float u_period;              // metres per texture repeat
out vec3 v_light;
out vec4 v_fog;
out vec2 v_uv;

void main() {
    vec3 p = vec3(u_center.x + a_xz.x, u_center.y, u_center.z + a_xz.y);
    v_light = light_at(vec3(0.0, 1.0, 0.0));
    v_fog = fog_at(p);
    v_uv = p.xz / u_period;
    gl_Position = u_view_proj * vec4(p, 1.0);
}
