#version 330 core
// Exact ray intersection with a sphere or a tapered tube (cone frustum side), lit, with
// the depth of the hit point written so impostors and meshes intersect correctly.
in vec3 v_world;
flat in vec3 v_a;
flat in vec4 v_axis;
flat in vec2 v_radius;
flat in vec4 v_color;

uniform mat4 u_view_proj;
uniform vec3 u_eye;

out vec4 f_color;

#include "lighting.glsl"

void main() {
    vec3 d = normalize(v_world - u_eye);
    vec3 oa = u_eye - v_a;
    float t;
    vec3 n;
    if (v_axis.w == 0.0) {
        float r = v_radius.x;
        float b = dot(oa, d);
        float c = dot(oa, oa) - r * r;
        float h = b * b - c;
        if (h < 0.0) discard;
        t = -b - sqrt(h);
        n = (oa + t * d) / r;
    } else {
        // |q|^2 - y^2 = (r0 + k y)^2 with q = oa + t d, y = q.w, k = (r1 - r0) / L
        vec3 w = v_axis.xyz;
        float len = v_axis.w;
        float k = (v_radius.y - v_radius.x) / len;
        float ya = dot(oa, w);
        float yd = dot(d, w);
        float ra = v_radius.x + k * ya;
        float A = 1.0 - yd * yd * (1.0 + k * k);
        float B = dot(oa, d) - ya * yd - ra * k * yd;
        float C = dot(oa, oa) - ya * ya - ra * ra;
        float h = B * B - A * C;
        if (h < 0.0 || abs(A) < 1e-9) discard;
        t = (-B - sqrt(h)) / A;
        float y = ya + t * yd;
        if (y < 0.0 || y > len || t < 0.0) discard;
        vec3 q = oa + t * d;
        vec3 radial = normalize(q - y * w);
        n = normalize(radial - k * w);
    }
    vec3 hit = u_eye + t * d;
    vec4 clip = u_view_proj * vec4(hit, 1.0);
    if (clip.z < -clip.w) discard;  // nearer than the near plane: clipped like a mesh
    gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
    f_color = vec4(shade(n, -d, v_color.rgb, v_color.a), 1.0);
}
