// Shared shading (pasted into fragment shaders by resources.load_program's #include):
// hemisphere ambient + a key light attached to the camera (up-left of it) + Blinn
// specular + a soft rim. Lighting in linear space; returns sRGB.
uniform vec3 u_light_dir;   // world, unit, toward the light
uniform vec3 u_sky;         // ambient from above (linear)
uniform vec3 u_ground;      // ambient from below (linear)
uniform vec3 u_key;         // key light colour (linear)

vec3 shade(vec3 n, vec3 V, vec3 srgb, float emissive) {
    vec3 base = srgb * srgb;  // ~ sRGB to linear
    vec3 amb = mix(u_ground, u_sky, 0.5 + 0.5 * n.y);
    float nl = dot(n, u_light_dir);
    float diff = 0.82 * max(nl, 0.0) + 0.18 * (nl * 0.5 + 0.5);  // slightly wrapped
    vec3 H = normalize(u_light_dir + V);
    float nh = max(dot(n, H), 0.0);
    float s2 = nh * nh;
    float s4 = s2 * s2;
    float s16 = s4 * s4 * s4 * s4;
    float spec = 0.28 * s16 * s16 * s16;  // nh^48 without pow (cheaper on software GL)
    float nv = max(dot(n, V), 0.0);
    float rim = 1.0 - nv;
    rim = 0.18 * rim * rim * rim;
    vec3 lit = base * (amb + diff * u_key) + vec3(spec) + rim * u_sky;
    vec3 glow = base * (0.55 + 0.6 * nv) + vec3(spec);
    vec3 c = mix(lit, glow, emissive);
    c = c / (1.0 + 0.15 * c);  // gentle shoulder against clipping
    return sqrt(clamp(c, 0.0, 1.0));  // ~ linear to sRGB
}
