#version 330 core
in vec3 v_light;
in vec4 v_fog;
in vec2 v_uv;
flat in float v_part;

uniform sampler2DArray u_tex;
uniform vec3 u_color;      // the state colour: banner and painted line
uniform vec3 u_frame;      // the posts' colour
uniform float u_checker;   // 1: the banner shows the start/finish checker
uniform float u_glow;      // how much the banner shines by itself
out vec4 frag;

void main() {
    vec3 c;
    if (v_part < 0.5) {
        c = u_frame * v_light;
    } else if (v_part < 1.5) {
        vec3 albedo = u_checker > 0.5 ? texture(u_tex, vec3(v_uv.x, v_uv.y * 0.5, 2.0)).rgb : u_color;
        float stripe = step(0.82, abs(v_uv.y * 2.0 - 1.0));  // coloured hems
        albedo = mix(albedo, u_color, stripe * u_checker);
        c = mix(albedo * v_light, albedo, u_glow);
    } else {
        c = mix(u_color * v_light, u_color, 0.3);
    }
    frag = vec4(mix(c, v_fog.rgb, v_fog.a), 1.0);
}
