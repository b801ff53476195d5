#version 330 core
in vec3 v_light;
in vec4 v_fog;
in vec2 v_uv;
flat in float v_layer;

uniform sampler2DArray u_tex;
uniform float u_length;         // track length: the start/finish line is at s = 0 and s = length
uniform float u_checker_half;   // half the checker band's length (m)
uniform float u_s_start;        // global arc length of this segment's first sample
uniform float u_seg_length;     // this segment's length (m)
uniform vec3 u_surfaces;        // road texture layers: this segment's, the previous's, the next's

out vec4 frag;

const float ROAD_PERIOD = 12.0;
const float WALL_PERIOD = 4.0;
const float BLEND_HALF = 1.0;   // a change of surface blends over 1 m either side of the joint

void main() {
    float s = v_uv.y;
    bool road = v_layer == 0.0;
    vec3 tc = vec3(v_uv.x, s / (road ? ROAD_PERIOD : WALL_PERIOD), road ? u_surfaces.x : v_layer);
    float line = abs(s) < abs(s - u_length) ? s : s - u_length;
    bool checker = road && abs(line) < u_checker_half;
    if (checker) {
        tc = vec3(v_uv.x, line / (2.0 * u_checker_half) + 0.5, 2.0);
    }
    vec3 albedo = texture(u_tex, tc).rgb;
    if (road && !checker) {
        // Half and half at a joint between two surfaces, each fully itself 1 m away.
        float local = s - u_s_start;
        float w_prev = u_surfaces.y != u_surfaces.x ?
            clamp(0.5 - local / (2.0 * BLEND_HALF), 0.0, 0.5) : 0.0;
        float w_next = u_surfaces.z != u_surfaces.x ?
            clamp(0.5 - (u_seg_length - local) / (2.0 * BLEND_HALF), 0.0, 0.5) : 0.0;
        if (w_prev > 0.0) {
            albedo = mix(albedo, texture(u_tex, vec3(tc.xy, u_surfaces.y)).rgb, w_prev);
        }
        if (w_next > 0.0) {
            albedo = mix(albedo, texture(u_tex, vec3(tc.xy, u_surfaces.z)).rgb, w_next);
        }
    }
    frag = vec4(mix(albedo * v_light, v_fog.rgb, v_fog.a), 1.0);
}
