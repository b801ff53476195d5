#version 330 core
#include "common.glsl"
// Trees and other props: flat colours, lit and fogged per vertex (they are small on screen).
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;
out vec3 v_color;
out vec4 v_fog;

void main() {
    v_color = a_color.rgb * light_at(normalize(a_normal));
    v_fog = fog_at(a_pos);
    gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
