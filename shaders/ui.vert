#version 330 core
layout(location = 0) in vec2 a_pos;     // pixels, y down from the top
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
layout(location = 3) in vec4 a_box;     // rounded box: position from the centre, half size
layout(location = 4) in float a_radius; // corner radius in pixels, < 0 for none
uniform vec2 u_size;
out vec2 v_uv;
out vec4 v_color;
out vec4 v_box;
flat out float v_radius;

void main() {
    v_uv = a_uv;
    v_color = a_color;
    v_box = a_box;
    v_radius = a_radius;
    gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, 1.0);
}
