#version 330 core
in vec3 v_light;
in vec4 v_fog;
in vec2 v_uv;
flat in float v_layer;

uniform sampler2DArray u_tex;
uniform float u_length;         // track length: the start/finish line is at s = 0 and s = length
uniform float u_checker_half;   // half the checker band's length (m)

out vec4 frag;

const float ROAD_PERIOD = 12.0;
const float WALL_PERIOD = 4.0;

void main() {
    float s = v_uv.y;
    vec3 tc = vec3(v_uv.x, s / (v_layer == 0.0 ? ROAD_PERIOD : WALL_PERIOD), v_layer);
    float line = abs(s) < abs(s - u_length) ? s : s - u_length;
    if (v_layer == 0.0 && abs(line) < u_checker_half) {
        tc = vec3(v_uv.x, line / (2.0 * u_checker_half) + 0.5, 2.0);
    }
    vec3 albedo = texture(u_tex, tc).rgb;
    frag = vec4(mix(albedo * v_light, v_fog.rgb, v_fog.a), 1.0);
}
