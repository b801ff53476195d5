#version 330 core
#include "common.glsl"
// A dome of directions around the eye, shaded per vertex: the gradient is smooth enough that
// interpolating it is invisible, and the fragment shader is then a plain copy (the sky can
// cover half the screen, and per-pixel work is what a software renderer pays for). Distant
// hills are part of the same mesh: directions just above the horizon, tinted towards u_hills.
layout(location = 0) in vec3 a_dir;   // unit direction
layout(location = 1) in float a_land; // 0 sky, > 0 how much of the hills' colour shows
uniform vec3 u_hills;
out vec3 v_color;

void main() {
    v_color = mix(sky_color(a_dir), u_hills, a_land);
    vec4 p = u_view_proj * vec4(a_dir, 0.0);  // w = 0: a direction, at infinity
    gl_Position = p.xyww;                     // on the far plane
}
