#version 330 core
in vec3 v_color;
in vec4 v_fog;
out vec4 frag;

void main() {
    frag = vec4(mix(v_color, v_fog.rgb, v_fog.a), 1.0);
}
