// The track's fragment shader; track_blend.frag defines SURFACE_BLEND for the segments whose
// neighbour has another surface. A software renderer runs both sides of a branch, so the
// blend's extra texture reads live in their own program, drawn only where they are needed.
in vec3 v_light;
in vec4 v_fog;
in vec2 v_uv;
flat in float v_layer;

uniform sampler2DArray u_tex;
uniform float u_length;         // track length: the start/finish line is at s = 0 and s = length
uniform float u_checker_half;   // half the checker band's length (m)
uniform vec3 u_surfaces;        // road texture layers: this segment's, the previous's, the next's
#ifdef SURFACE_BLEND
uniform float u_s_start;        // global arc length of this segment's first sample
uniform float u_seg_length;     // this segment's length (m)
uniform float u_blend_half;     // a change of surface blends this far either side of the joint
#endif

out vec4 frag;

const float ROAD_PERIOD = 12.0;
const float WALL_PERIOD = 4.0;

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
#ifdef SURFACE_BLEND
    if (road && !checker) {
        // Half and half at a joint between two surfaces, each fully itself u_blend_half away:
        // mixed with the nearer joint's neighbour (one more texture read, not two).
        float local = s - u_s_start;
        bool start = local < u_seg_length - local;
        float d = start ? local : u_seg_length - local;
        float w = clamp(0.5 - d / (2.0 * u_blend_half), 0.0, 0.5);
        vec3 other = texture(u_tex, vec3(tc.xy, start ? u_surfaces.y : u_surfaces.z)).rgb;
        albedo = mix(albedo, other, w);
    }
#endif
    frag = vec4(mix(albedo * v_light, v_fog.rgb, v_fog.a), 1.0);
}
