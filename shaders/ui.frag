#version 330 core
in vec2 v_uv;
in vec4 v_color;
in vec4 v_box;
flat in float v_radius;
uniform sampler2D u_tex;
out vec4 frag;

void main() {
    vec4 t = texture(u_tex, v_uv);
    float a = t.a * v_color.a;
    if (v_radius >= 0.0) {
        vec2 q = abs(v_box.xy) - (v_box.zw - vec2(v_radius));
        float d = length(max(q, 0.0)) + min(max(q.x, q.y), 0.0) - v_radius;
        a *= clamp(0.5 - d, 0.0, 1.0);
    }
    frag = vec4(t.rgb * v_color.rgb, a);
}
