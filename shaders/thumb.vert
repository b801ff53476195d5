#version 330 core
// The track seen from straight above, for the browser's thumbnails: world x to the right,
// world -z up the image, higher road nearer (drawn over what it crosses).
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_material;
uniform vec2 u_center;  // world (x, z) at the image's centre
uniform vec2 u_half;    // world half extents the image shows (x, z)
uniform vec2 u_height;  // the lowest y and the height range
out vec3 v_normal;
out float v_material;
out float v_height;

void main() {
    v_normal = a_normal;
    v_material = a_material;
    v_height = clamp((a_pos.y - u_height.x) / max(u_height.y, 1e-3), 0.0, 1.0);
    vec2 xy = (a_pos.xz - u_center) / u_half;
    gl_Position = vec4(xy.x, -xy.y, 0.99 - 1.98 * v_height, 1.0);
}
