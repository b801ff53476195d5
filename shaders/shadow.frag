#version 330 core
in vec2 v_xy;
uniform float u_strength;
out vec4 frag;

void main() {
    vec2 q = abs(v_xy);
    float d = length(max(q - vec2(0.55), 0.0)) / 0.45;  // a rounded rectangle, soft edges
    frag = vec4(0.0, 0.0, 0.0, u_strength * (1.0 - smoothstep(0.0, 1.0, d)));
}
