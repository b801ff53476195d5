// Per-frame data shared by every program (one uniform buffer, see game/gfx/frame.py).
layout(std140) uniform Frame {
    mat4 u_view_proj;
    mat4 u_inv_view_proj;
    vec4 u_eye;             // xyz camera position, w seconds
    vec4 u_sun_dir;         // xyz unit vector towards the sun
    vec4 u_sun_color;
    vec4 u_zenith;
    vec4 u_horizon;
    vec4 u_ambient_sky;
    vec4 u_ambient_ground;
    vec4 u_fog;             // x 1 / fog distance, y far plane
    vec4 u_screen;          // width, height, 1 / width, 1 / height
};

// Sky colour in direction d (unit): also the haze colour, so distant things fade into the sky.
vec3 sky_color(vec3 d) {
    vec3 c = mix(u_horizon.rgb, u_zenith.rgb, sqrt(clamp(d.y, 0.0, 1.0)));
    c = mix(c, u_horizon.rgb * 0.9, clamp(-d.y * 4.0, 0.0, 1.0));
    float s = max(dot(d, u_sun_dir.xyz), 0.0);
    return c + u_sun_color.rgb * (0.22 * s * s * s * s * s * s);
}

// Fog colour (rgb) and amount (a) for a world position: exp-squared in distance.
vec4 fog_at(vec3 world) {
    vec3 d = world - u_eye.xyz;
    float dist = max(length(d), 1e-4);
    float x = dist * u_fog.x;
    return vec4(sky_color(d / dist), 1.0 - exp(-x * x));
}

// Sun and hemispheric ambient light for a unit normal.
vec3 light_at(vec3 n) {
    float sun = max(dot(n, u_sun_dir.xyz), 0.0);
    vec3 amb = mix(u_ambient_ground.rgb, u_ambient_sky.rgb, n.y * 0.5 + 0.5);
    return amb + u_sun_color.rgb * sun;
}

// The same light for a road upside down as for one upright: the normal mirrored into the upper
// hemisphere. At the top of a loop the road faces the ground and the camera beneath it; lit by
// its true normal it would get only the ground's dim ambient and read as almost black.
vec3 light_either_way_up(vec3 n) {
    return light_at(vec3(n.x, abs(n.y), n.z));
}
