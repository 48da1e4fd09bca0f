#version 330 core
// Grid line colour: fades with the distance from the grid centre; minor/major lines
// fade out where they would be closer than a few pixels apart on screen (no moire).
in vec3 v_world;
flat in int v_kind;
uniform vec3 u_color;        // line colour (sRGB)
uniform vec2 u_center;       // grid centre (x, z)
uniform float u_extent;      // fade-out radius, file units
uniform vec3 u_eye;
uniform vec3 u_forward;      // camera forward, unit
uniform float u_px_per_unit; // pixels per file unit at depth 1
uniform float u_minor;       // minor spacing, file units
uniform float u_minor_fade;  // minor lines are gone at this fraction of u_extent
out vec4 f_color;
void main() {
    float dist = length(v_world.xz - u_center) / u_extent;
    float fade = 1.0 - smoothstep(0.2, 1.0, dist);
    float depth = max(dot(v_world - u_eye, u_forward), 1e-6);
    float spacing_px = u_minor * u_px_per_unit / depth;
    vec3 c = u_color;
    float a;
    if (v_kind == 0) {
        a = 0.16 * smoothstep(4.0, 10.0, spacing_px);
        a *= 1.0 - smoothstep(0.15 * u_minor_fade, u_minor_fade, dist);
    } else if (v_kind == 1) {
        a = 0.34 * smoothstep(4.0, 10.0, 5.0 * spacing_px);
    } else {
        a = 0.42;
        c = v_kind == 2 ? vec3(0.86, 0.36, 0.36) : vec3(0.36, 0.52, 0.92);
    }
    f_color = vec4(c, a * fade);
}
