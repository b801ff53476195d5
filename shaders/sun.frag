#version 330 core
#include "common.glsl"
in vec2 v_corner;
out vec4 frag;

void main() {
    float r = length(v_corner);
    float disc = 1.0 - smoothstep(0.16, 0.19, r);
    float corona = pow(max(1.0 - r, 0.0), 3.0) * 0.45;
    frag = vec4(u_sun_color.rgb * (disc * 1.2 + corona), 1.0);  // added to the sky
}
