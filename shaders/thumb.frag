#version 330 core
in vec3 v_normal;
in float v_material;  // 0 road, 1 wall, 2 underside, 3 cap
in float v_height;
out vec4 frag;

void main() {
    vec3 n = normalize(v_normal);
    float light = 0.6 + 0.4 * abs(dot(n, normalize(vec3(0.35, 0.85, 0.25))));
    vec3 base = vec3(0.50, 0.52, 0.56);               // asphalt
    if (v_material > 0.5) base = vec3(0.92, 0.36, 0.26); // walls: the kerb's red
    if (v_material > 1.5) base = vec3(0.30, 0.31, 0.34); // underside and caps
    base *= 0.7 + 0.5 * v_height;                     // what is higher is brighter
    frag = vec4(base * light, 1.0);
}
