#version 330 core
#include "common.glsl"
// Thick lines and round markers in screen space (core profiles have no wide lines): each
// vertex knows both ends of its line; a marker is a line whose ends coincide.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_other;
layout(location = 2) in vec2 a_corner;   // x: side (-1, 1), y: along (-1 start, 1 end)
layout(location = 3) in vec4 a_color;
layout(location = 4) in float a_size;    // pixels: line width or marker diameter
out vec4 v_color;
out vec2 v_corner;
flat out float v_marker;
flat out float v_size;

// Pull towards the eye by a small share of the distance, so a marker or line lying on the
// road is not cut in half by the surface it marks.
vec3 pulled(vec3 w, float share) {
    vec3 to_eye = u_eye.xyz - w;
    return w + to_eye * share;
}

void main() {
    float share = a_pos == a_other ? 0.03 : 0.01;
    vec4 p = u_view_proj * vec4(pulled(a_pos, share), 1.0);
    vec4 q = u_view_proj * vec4(pulled(a_other, share), 1.0);
    vec2 px = u_screen.zw * 2.0;  // one pixel in NDC
    float marker = a_pos == a_other ? 1.0 : 0.0;
    vec2 offset;
    if (marker > 0.5) {
        offset = a_corner * (a_size * 0.5 + 1.0);
    } else {
        // Move an end that is behind the camera along the line to just in front of it.
        const float W = 1e-2;
        if (p.w < W && q.w >= W) p = mix(p, q, (W - p.w) / (q.w - p.w));
        if (q.w < W && p.w >= W) q = mix(q, p, (W - q.w) / (p.w - q.w));
        vec2 d = (q.xy / q.w - p.xy / p.w) / px;
        d = length(d) > 1e-6 ? normalize(d) : vec2(1.0, 0.0);
        offset = vec2(-d.y, d.x) * a_corner.x * (a_size * 0.5 + 1.0);
    }
    gl_Position = p + vec4(offset * px * p.w, 0.0, 0.0);
    v_color = a_color;
    v_corner = a_corner;
    v_marker = marker;
    v_size = a_size;
}
