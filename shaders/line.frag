#version 330 core
in vec4 v_color;
in vec2 v_corner;
flat in float v_marker;
flat in float v_size;
uniform float u_alpha;   // dimming for the parts hidden behind the track
out vec4 frag;

void main() {
    float r = v_marker > 0.5 ? length(v_corner) : abs(v_corner.x);
    float edge = (v_size * 0.5 + 1.0) * (1.0 - r);     // pixels to the outer edge
    float a = clamp(edge, 0.0, 1.0);
    vec3 c = v_color.rgb;
    if (v_marker > 0.5) {
        float ring = clamp(edge - 2.0, 0.0, 1.0);        // a dark outline makes it readable
        c = mix(vec3(0.05), c, ring);
    }
    if (a <= 0.0) discard;
    frag = vec4(c, v_color.a * a * u_alpha);
}
