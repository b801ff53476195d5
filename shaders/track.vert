#version 330 core
#include "common.glsl"
// Lighting and fog are per vertex: normals are flat across each face of the profile and change
// slowly along the track, and on a software renderer every per-pixel instruction counts.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;        // u across the face, v local arc length (m)
layout(location = 3) in float a_material; // ROAD 0, WALL 1, UNDERSIDE 2, CAP 3

uniform float u_s_start;    // global arc length of this segment's first sample
uniform vec3 u_tint[4];     // albedo multiplier per material

out vec3 v_light;
out vec4 v_fog;
out vec2 v_uv;              // u, global arc length
flat out float v_layer;

const float ROAD_PERIOD = 12.0;
const float WALL_PERIOD = 4.0;

void main() {
    int m = int(a_material + 0.5);
    vec3 n = normalize(a_normal);
    // The road and its walls are what the player reads, whichever way up they are driven.
    v_light = (m <= 1 ? light_either_way_up(n) : light_at(n)) * u_tint[m];
    v_fog = fog_at(a_pos);
    v_uv = vec2(a_uv.x, a_uv.y + u_s_start);
    v_layer = m == 0 ? 0.0 : 1.0;
    gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
