#version 330 core
#include "common.glsl"
in vec3 v_world;
flat in vec3 v_normal;
flat in vec4 v_color;
uniform vec4 u_ghost;  // the ghost car: rgb tint, a its opacity (0: the solid car)
out vec4 frag;

void main() {
    vec3 n = normalize(v_normal);
    vec3 c;
    if (v_color.a > 0.99) {
        c = v_color.rgb;  // lamps glow
    } else {
        vec3 view = normalize(u_eye.xyz - v_world);
        vec3 h = normalize(view + u_sun_dir.xyz);
        float spec = pow(max(dot(n, h), 0.0), 48.0) * v_color.a;
        float rim = pow(1.0 - max(dot(n, view), 0.0), 3.0) * 0.25 * v_color.a;
        c = v_color.rgb * light_at(n) + u_sun_color.rgb * spec + sky_color(reflect(-view, n)) * rim;
    }
    vec4 fog = fog_at(v_world);
    if (u_ghost.a > 0.0) {
        c = mix(c, u_ghost.rgb, 0.55) + u_ghost.rgb * 0.15;
        frag = vec4(mix(c, fog.rgb, fog.a), u_ghost.a);
    } else {
        frag = vec4(mix(c, fog.rgb, fog.a), 1.0);
    }
}
