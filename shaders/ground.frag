#version 330 core
in vec3 v_light;
in vec4 v_fog;
in vec2 v_uv;
uniform sampler2D u_tex;
out vec4 frag;

void main() {
    vec3 albedo = texture(u_tex, v_uv).rgb;
    frag = vec4(mix(albedo * v_light, v_fog.rgb, v_fog.a), 1.0);
}
